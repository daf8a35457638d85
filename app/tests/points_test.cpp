// app/tests/points_test.cpp — the grid's parsing and order, the shards' split, parallel_for's
// order-independence and the journal's lines (app/points.hpp).
#include "app/points.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <stdexcept>

#include <unistd.h>

namespace si = stringimpact;

namespace {

std::string refusal(const std::string& text) {
  try {
    si::parse_grid_axis(text);
  } catch (const si::SceneError& e) {
    EXPECT_EQ(e.key(), "--grid");
    return e.what();
  }
  return "";
}

TEST(Grid, ParsesLinearAndLogAxes) {
  const si::GridAxis a = si::parse_grid_axis("impactor.angle_deg=0:89:90");
  EXPECT_EQ(a.key, "impactor.angle_deg");
  EXPECT_FALSE(a.log);
  const auto v = a.values();
  ASSERT_EQ(v.size(), 90u);
  EXPECT_EQ(v.front(), 0);
  EXPECT_EQ(v.back(), 89);
  EXPECT_EQ(v[1], 1);
  const si::GridAxis b = si::parse_grid_axis("string.support_stiffness=log:1e-6:1e4:41");
  EXPECT_TRUE(b.log);
  const auto w = b.values();
  ASSERT_EQ(w.size(), 41u);
  EXPECT_EQ(w.front(), 1e-6);
  EXPECT_EQ(w.back(), 1e4);
  for (std::size_t i = 0; i < w.size(); ++i)
    EXPECT_NEAR(std::log10(w[i]), -6 + 0.25 * i, 1e-12) << i;
  EXPECT_EQ(b.spec(), "string.support_stiffness=log:1e-06:10000:41");  // shortest round trip
  EXPECT_EQ(si::parse_grid_axis(b.spec()).values(), w);  // the spec reads back exactly
  EXPECT_EQ(si::parse_grid_axis("impactor.mass=2:2:1").values(), std::vector<double>{2});
}

TEST(Grid, RefusesMalformedSpecs) {
  EXPECT_NE(refusal("impactor.mass").find("no KEY="), std::string::npos);
  EXPECT_NE(refusal("=1:2:3").find("no KEY="), std::string::npos);
  EXPECT_NE(refusal("impactor.mass=1:2").find("three fields"), std::string::npos);
  EXPECT_NE(refusal("impactor.mass=1:2:3:4").find("three fields"), std::string::npos);
  EXPECT_NE(refusal("impactor.mass=1:2:0").find("N = '0'"), std::string::npos);
  EXPECT_NE(refusal("impactor.mass=1:2:-3").find("N = '-3'"), std::string::npos);
  EXPECT_NE(refusal("impactor.mass=1:2:x").find("N = 'x'"), std::string::npos);
  EXPECT_NE(refusal("impactor.mass=a:2:3").find("A = 'a'"), std::string::npos);
  EXPECT_NE(refusal("impactor.mass=1:inf:3").find("B = 'inf'"), std::string::npos);
  EXPECT_NE(refusal("impactor.mass=2:1:3").find("A must be < B"), std::string::npos);
  EXPECT_NE(refusal("impactor.mass=1:2:1").find("N = 1"), std::string::npos);
  EXPECT_NE(refusal("impactor.mass=log:0:2:3").find("log:"), std::string::npos);
  EXPECT_NE(refusal("impactor.mass=log:-1:2:3").find("log:"), std::string::npos);
  EXPECT_NE(refusal("impactor.colour=1:2:3").find("not a numeric scene key"), std::string::npos);
}

TEST(Grid, ProductIsRowMajorFirstAxisSlowest) {
  const si::Grid g = si::make_grid({si::parse_grid_axis("impactor.mass=1:3:3"),
                                    si::parse_grid_axis("impactor.angle_deg=0:10:2")});
  ASSERT_EQ(g.size(), 6u);
  EXPECT_EQ(g.point(0), (std::vector<double>{1, 0}));
  EXPECT_EQ(g.point(1), (std::vector<double>{1, 10}));
  EXPECT_EQ(g.point(2), (std::vector<double>{2, 0}));
  EXPECT_EQ(g.point(5), (std::vector<double>{3, 10}));
  EXPECT_THROW(si::make_grid({si::parse_grid_axis("impactor.mass=1:3:3"),
                              si::parse_grid_axis("impactor.mass=1:3:3")}),
               si::SceneError);
  EXPECT_THROW(si::make_grid({}), si::SceneError);
  EXPECT_THROW(si::make_grid({si::parse_grid_axis("impactor.mass=1:3:10000"),
                              si::parse_grid_axis("impactor.angle_deg=0:10:10000")}),
               si::SceneError);
}

TEST(Shard, ParsesAndSplitsEveryPointOnce) {
  EXPECT_THROW(si::parse_shard("0/2"), si::SceneError);
  EXPECT_THROW(si::parse_shard("3/2"), si::SceneError);
  EXPECT_THROW(si::parse_shard("1/0"), si::SceneError);
  EXPECT_THROW(si::parse_shard("1"), si::SceneError);
  EXPECT_THROW(si::parse_shard("1/2/3"), si::SceneError);
  EXPECT_THROW(si::parse_shard("a/2"), si::SceneError);
  for (int n = 1; n <= 7; ++n) {
    std::vector<int> owners(100, 0);
    for (int i = 1; i <= n; ++i) {
      const si::Shard s = si::parse_shard(std::to_string(i) + "/" + std::to_string(n));
      for (std::size_t p = 0; p < owners.size(); ++p) owners[p] += s.owns(p);
    }
    EXPECT_TRUE(std::all_of(owners.begin(), owners.end(), [](int c) { return c == 1; })) << n;
  }
}

TEST(Shard, FromASlurmJobArray) {
  ::unsetenv("SLURM_ARRAY_TASK_ID");
  EXPECT_FALSE(si::shard_from_slurm());
  ::setenv("SLURM_ARRAY_TASK_ID", "7", 1);
  ::setenv("SLURM_ARRAY_TASK_COUNT", "4", 1);
  ::setenv("SLURM_ARRAY_TASK_MIN", "5", 1);  // --array=5-8
  const auto s = si::shard_from_slurm();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->index, 3);
  EXPECT_EQ(s->count, 4);
  ::setenv("SLURM_ARRAY_TASK_ID", "9", 1);  // --array=1-9:2 style: not contiguous
  EXPECT_THROW(si::shard_from_slurm(), si::SceneError);
  ::unsetenv("SLURM_ARRAY_TASK_COUNT");
  EXPECT_THROW(si::shard_from_slurm(), si::SceneError);
  ::unsetenv("SLURM_ARRAY_TASK_ID");
  ::unsetenv("SLURM_ARRAY_TASK_MIN");
}

TEST(ParallelFor, EveryIndexOnceAndTheLowestFailure) {
  for (int jobs : {1, 2, 5}) {
    std::vector<std::atomic<int>> seen(1000);
    si::parallel_for(seen.size(), jobs, [&](std::size_t i) { ++seen[i]; });
    EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](const auto& c) { return c == 1; }));
  }
  try {
    si::parallel_for(50, 1, [](std::size_t i) {
      if (i == 7 || i == 30) throw std::runtime_error(std::to_string(i));
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "7");
  }
}

// The pilot of a 40 x 25 grid: every 4th value of each axis and the last, 11 x 7 points; the
// nearest pilot of any point is one, within half a stride on each axis (or the axis's last).
TEST(PilotOrder, PilotIsEveryFourthValueAndTheLastAndNearestIsClose) {
  const std::vector<std::size_t> shape = {40, 25};
  std::size_t pilots = 0;
  for (std::size_t i = 0; i < 1000; ++i) {
    pilots += si::is_pilot(shape, i);
    const std::size_t p = si::nearest_pilot(shape, i);
    ASSERT_TRUE(si::is_pilot(shape, p)) << i;
    const auto d = [](std::size_t a, std::size_t b) { return a > b ? a - b : b - a; };
    EXPECT_LE(d(p / 25, i / 25), 2u) << i;
    EXPECT_LE(d(p % 25, i % 25), 2u) << i;
    if (si::is_pilot(shape, i)) {
      EXPECT_EQ(p, i);
    }
  }
  EXPECT_EQ(pilots, 11u * 7u);
  // A short axis (fewer than 8 values) is all pilot.
  for (std::size_t i = 0; i < 5 * 3; ++i) EXPECT_TRUE(si::is_pilot({5, 3}, i)) << i;
}

// Every point once, the pilot first, then the rest slowest first: with one thread, the first
// point after the pilot lies next to the slow corner; a resumed sweep's known times count.
TEST(PilotOrder, EveryPointOncePilotFirstThenSlowestFirst) {
  const std::vector<std::size_t> shape = {40, 25};
  const std::size_t slow = 39 * 25 + 0;  // the last line's first point, a pilot
  const auto cost = [&](std::size_t i) { return i == slow ? 1.0 : 1e-6 * (i % 7); };
  const std::vector<double> unknown(1000, std::nan(""));
  for (int jobs : {1, 2, 5}) {
    std::vector<std::size_t> todo(1000);
    for (std::size_t i = 0; i < todo.size(); ++i) todo[i] = i;
    std::vector<std::atomic<int>> seen(1000);
    std::mutex m;
    std::vector<std::size_t> order;
    si::parallel_for_pilot(shape, todo, unknown, jobs, [&](std::size_t i) {
      ++seen[i];
      std::lock_guard<std::mutex> lock(m);
      order.push_back(i);
      return cost(i);
    });
    EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](const auto& c) { return c == 1; }));
    if (jobs != 1) continue;
    for (std::size_t k = 0; k < 77; ++k) EXPECT_TRUE(si::is_pilot(shape, order[k])) << k;
    EXPECT_EQ(si::nearest_pilot(shape, order[77]), slow);
  }
  // Resumed: the pilot is done (its times in the journal); only the rest is solved, the slow
  // corner's neighbours first.
  std::vector<double> known(1000, std::nan(""));
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < 1000; ++i)
    if (si::is_pilot(shape, i))
      known[i] = cost(i);
    else
      todo.push_back(i);
  std::vector<std::size_t> order;
  si::parallel_for_pilot(shape, todo, known, 1, [&](std::size_t i) {
    order.push_back(i);
    return cost(i);
  });
  ASSERT_EQ(order.size(), 1000u - 77u);
  EXPECT_EQ(si::nearest_pilot(shape, order[0]), slow);
}

TEST(PilotOrder, TheLowestFailedPointIsRethrown) {
  std::vector<std::size_t> todo(200);
  for (std::size_t i = 0; i < todo.size(); ++i) todo[i] = i;
  for (int jobs : {1, 2, 5}) {
    // Point 32 is in the pilot (solved early), 7 is not, and nothing above 32 is started after
    // it failed: 7 is reported, as in index order.
    std::atomic<int> above{0};
    try {
      si::parallel_for_pilot({200}, todo, std::vector<double>(200, std::nan("")), jobs,
                             [&](std::size_t i) -> double {
                               if (i == 7 || i == 32) throw std::runtime_error(std::to_string(i));
                               if (i > 40 && !si::is_pilot({200}, i)) ++above;
                               return 0;
                             });
      FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "7");
    }
    if (jobs == 1) {
      EXPECT_EQ(above, 0);
    }
  }
}

si::PointRecord sample_record(std::size_t i) {
  si::PointRecord r;
  r.index = i;
  r.contact.ended = true;
  r.contact.end_reason = "force_zero";
  r.contact.duration = 4.5802406880934 + 1e-17 * i;
  r.contact.normal_velocity = 0.1 + i;
  r.contact.tangential_velocity = -1.0 / 3;
  r.contact.slide = 1e-300;
  r.contact.restitution = 0.7357588823428847;
  r.contact.reflection_angle_deg = 45.000000000000007;
  r.contact.deflection = -0.0294698602928599;
  r.error_estimate = 9.9999999999999998e-13;
  r.tolerance_estimate = 1e-12;
  r.requested_tol = 1e-10;
  r.tolerance_met = true;
  r.wall_seconds = 0.0012;
  return r;
}

TEST(Journal, LinesRoundTripExactlyAndTornLinesAreDropped) {
  const si::PointRecord r = sample_record(12);
  const std::string line = si::journal_line(r);
  ASSERT_EQ(line.back(), '\n');
  const auto back = si::parse_journal_line(std::string_view(line).substr(0, line.size() - 1));
  ASSERT_TRUE(back);
  EXPECT_EQ(si::journal_line(*back), line);  // every number read back to the bit
  EXPECT_EQ(back->contact.duration, r.contact.duration);
  for (std::size_t cut = 0; cut + 1 < line.size(); ++cut)
    EXPECT_FALSE(si::parse_journal_line(std::string_view(line).substr(0, cut))) << cut;
  std::string flipped = line.substr(0, line.size() - 1);
  flipped[20] = flipped[20] == '1' ? '2' : '1';
  EXPECT_FALSE(si::parse_journal_line(flipped));
}

TEST(Journal, BisectionLinesCarryTheirValues) {
  si::PointRecord b = sample_record(0);
  b.at = std::vector<double>{0.1, 3.4566643619537363};
  const std::string line = si::journal_line(b);
  EXPECT_NE(line.find("\"b\":[0.1,3.4566643619537363]"), std::string::npos) << line;
  EXPECT_EQ(line.find("\"i\":"), std::string::npos) << line;
  const auto back = si::parse_journal_line(std::string_view(line).substr(0, line.size() - 1));
  ASSERT_TRUE(back && back->at);
  EXPECT_EQ(*back->at, *b.at);
  const auto file = std::filesystem::temp_directory_path() /
                    ("points_test_b_" + std::to_string(::getpid()) + ".jsonl");
  {
    std::ofstream out(file, std::ios::binary);
    out << line << si::journal_line(sample_record(2)) << line;  // the repeated one dropped
  }
  const si::JournalContents j = si::read_journal(file, [](std::size_t) { return true; });
  std::filesystem::remove(file);
  ASSERT_EQ(j.records.size(), 1u);
  ASSERT_EQ(j.bisections.size(), 1u);
  EXPECT_EQ(j.dropped, 1u);
  EXPECT_EQ(*j.bisections[0].at, *b.at);
}

TEST(Journal, ReadKeepsValidLinesOnceAndDropsTheRest) {
  const auto file = std::filesystem::temp_directory_path() /
                    ("points_test_" + std::to_string(::getpid()) + ".jsonl");
  {
    std::ofstream out(file, std::ios::binary);
    out << si::journal_line(sample_record(0)) << si::journal_line(sample_record(3))
        << "garbage\n"
        << si::journal_line(sample_record(0))  // repeated
        << si::journal_line(sample_record(9))  // not ours (keep says no)
        << si::journal_line(sample_record(4)).substr(0, 30);  // torn
  }
  const si::JournalContents j = si::read_journal(file, [](std::size_t i) { return i < 8; });
  std::filesystem::remove(file);
  ASSERT_EQ(j.records.size(), 2u);
  EXPECT_EQ(j.records[0].index, 0u);
  EXPECT_EQ(j.records[1].index, 3u);
  EXPECT_EQ(j.dropped, 4u);
  EXPECT_EQ(j.text, si::journal_line(sample_record(0)) + si::journal_line(sample_record(3)));
}

}  // namespace
