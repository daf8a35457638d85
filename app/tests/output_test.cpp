// app/tests/output_test.cpp — the output directory and gnuplot (app/output.hpp,
// app/plots.hpp): atomic files that never follow a link, --force removing our previous files
// only, a control character in --output refused before anything exists, the files of a run,
// and gnuplot run on a fixed script with user strings as arguments.
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "app/output.hpp"
#include "app/plots.hpp"
#include "core/report.hpp"
#include "core/tests/fixtures.hpp"

namespace si = stringimpact;
namespace fs = std::filesystem;

namespace {

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void put(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// A fresh scratch directory per test, removed afterwards.
class Scratch : public ::testing::Test {
 protected:
  fs::path root;
  void SetUp() override {
    root = fs::temp_directory_path() /
           ("stringimpact_report_tests_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root);
    fs::create_directories(root);
  }
  void TearDown() override { fs::remove_all(root); }
};

using si::test::outcome_with;

using si::test::fake_outcome;

// The strings a user could try on a plot (core/tests/fixtures.hpp).
const auto& nasty = si::test::hostile_strings;

}  // namespace

// ---- a control character in the path --------------------------------------------------------

TEST_F(Scratch, OutputDirWithAControlCharacterIsRefusedBeforeAnythingExists) {
  const fs::path dir = root / "o\nsystem 'touch PWNED'\n#";
  try {
    si::check_output_dir(dir, false);
    ADD_FAILURE() << "accepted a newline in --output";
  } catch (const si::SceneError& e) {
    EXPECT_EQ(e.key(), "--output");
  }
  EXPECT_THROW(si::OutputDir{dir}, si::SceneError);
  EXPECT_TRUE(fs::is_empty(root));
}

// ---- names ----------------------------------------------------------------------------------

TEST(ReportNames, OursAndNotOurs) {
  for (const char* n : {"summary.json", "timeseries.csv", "timeseries.png", "snapshot_0.csv",
                        "snapshot_17.csv", "sweep.csv", "sweep.png", "jumps.json",
                        "timeseries.pdf", "timeseries.svg", "sweep.svg", "sweep.pdf",
                        "validate-errors.svg", "validate-orders.pdf"})
    EXPECT_TRUE(si::is_output_name(n)) << n;
  for (const char* n : {"snapshot_.csv", "snapshot_x.csv", "snapshot_1.csv.bak", "notes.txt",
                        "summary.json~", ".summary.json.tmp-12", "plot.gp", "sweep.gif",
                        "timeseries.PNG", "sweep.eps", "summary.svg"})
    EXPECT_FALSE(si::is_output_name(n)) << n;
  for (const char* n : {".summary.json.tmp-12", ".snapshot_3.csv.tmp-99", ".plot.gp.tmp-1",
                        ".timeseries.png.tmp-4242", "jumps.json"})
    EXPECT_TRUE(si::is_output_or_temporary_name(n)) << n;
  for (const char* n : {".summary.json.tmp-", ".summary.json.tmp-1x", ".notes.txt.tmp-3",
                        ".tmp-3", "..tmp-3", ".plot.gp"})
    EXPECT_FALSE(si::is_output_or_temporary_name(n)) << n;
}

// ---- atomic files, links, stale files ------------------------------------------------------

TEST_F(Scratch, WriteReplacesALinkAndNeverWritesThroughIt) {
  const fs::path outside = root / "outside.txt", dir = root / "out";
  put(outside, "outside\n");
  fs::create_directories(dir);
  fs::create_symlink(outside, dir / "summary.json");
  {
    si::OutputDir out(dir);
    out.write("summary.json", "{}\n");
  }
  EXPECT_EQ(read(outside), "outside\n");
  EXPECT_FALSE(fs::is_symlink(dir / "summary.json"));
  EXPECT_EQ(read(dir / "summary.json"), "{}\n");
  for (const auto& e : fs::directory_iterator(dir))  // no temporary left
    EXPECT_EQ(e.path().filename(), "summary.json");
}

TEST_F(Scratch, ATemporaryNameTakenByALinkIsRefusedNotFollowed) {
  const fs::path outside = root / "outside.txt", dir = root / "out";
  put(outside, "outside\n");
  fs::create_directories(dir);
  const std::string tmp = ".summary.json.tmp-" + std::to_string(::getpid());
  fs::create_symlink(outside, dir / tmp);
  {
    si::OutputDir out(dir);
    try {
      out.write("summary.json", "{}\n");
      ADD_FAILURE() << "wrote through a link at the temporary name";
    } catch (const si::SceneError& e) {
      EXPECT_EQ(e.key(), "--output");
    }
  }
  EXPECT_EQ(read(outside), "outside\n");
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
  EXPECT_TRUE(fs::is_symlink(dir / tmp));  // not ours to remove: it was there before
}

TEST_F(Scratch, RemovePreviousRemovesOursOnlyAndNeverFollowsLinks) {
  const fs::path dir = root / "out", outside = root / "outside.txt", outdir = root / "keepdir";
  fs::create_directories(dir);
  fs::create_directories(outdir);
  put(outdir / "precious", "p\n");
  put(outside, "outside\n");
  for (const char* n : {"summary.json", "timeseries.csv", "snapshot_0.csv", "snapshot_12.csv",
                        "sweep.csv", "jumps.json", ".summary.json.tmp-1", ".plot.gp.tmp-77"})
    put(dir / n, "old\n");
  fs::create_symlink(outside, dir / "timeseries.png");
  fs::create_symlink(outdir, dir / "sweep.png");
  for (const char* n : {"notes.txt", "snapshot_1.csv.bak", ".hidden"}) put(dir / n, "mine\n");
  fs::create_directories(dir / "snapshot_5.csv");  // a directory under one of our names
  std::vector<std::string> removed;
  {
    si::OutputDir out(dir);
    removed = out.remove_previous();
  }
  ASSERT_GE(removed.size(), 2u);
  EXPECT_EQ(removed[0], "summary.json");  // the marker first
  EXPECT_EQ(removed[1], "jumps.json");
  EXPECT_EQ(removed.size(), 10u);
  std::set<std::string> left;
  for (const auto& e : fs::directory_iterator(dir)) left.insert(e.path().filename().string());
  EXPECT_EQ(left, (std::set<std::string>{"notes.txt", "snapshot_1.csv.bak", ".hidden",
                                         "snapshot_5.csv"}));
  EXPECT_EQ(read(outside), "outside\n");
  EXPECT_EQ(read(outdir / "precious"), "p\n");
  // check_output_dir refuses --force over a directory under one of our names.
  EXPECT_THROW(si::check_output_dir(dir, true), si::SceneError);
  fs::remove(dir / "snapshot_5.csv");
  EXPECT_NO_THROW(si::check_output_dir(dir, true));
}

TEST_F(Scratch, ForceReplacesThePreviousRunsFiles) {
  const fs::path dir = root / "out";
  const si::Scene sc = si::default_scene();
  si::Outcome o = outcome_with(1e-9);
  for (int k = 0; k < 4; ++k) o.snapshots.push_back({1.0 + k, {-1, 0, 1}, {0, -0.5, 0}});
  const std::string saved_path = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", "/nonexistent", 1);  // no plot: this test is about the files
  std::vector<std::string> messages;
  si::write_outputs(dir, false, sc, o, &messages);
  put(dir / "notes.txt", "mine\n");
  EXPECT_TRUE(fs::exists(dir / "snapshot_3.csv"));
  ASSERT_EQ(messages.size(), 1u);
  EXPECT_NE(messages[0].find("note: gnuplot is not installed"), std::string::npos);
  o.snapshots.resize(1);
  o.snapshots[0].t = 9;
  const auto written = si::write_outputs(dir, true, sc, o, &messages);
  ASSERT_FALSE(written.empty());
  EXPECT_EQ(written.back().filename(), "summary.json");  // the last one written
  std::set<std::string> left;
  for (const auto& e : fs::directory_iterator(dir)) left.insert(e.path().filename().string());
  EXPECT_EQ(left, (std::set<std::string>{"notes.txt", "summary.json", "timeseries.csv",
                                         "snapshot_0.csv"}));
  EXPECT_EQ(read(dir / "snapshot_0.csv").substr(0, 8), "# t = 9\n");
  ::setenv("PATH", saved_path.c_str(), 1);
}

// ---- gnuplot --------------------------------------------------------------------------------

class Gnuplot : public Scratch {
 protected:
  std::string saved_path;
  void SetUp() override {
    Scratch::SetUp();
    saved_path = std::getenv("PATH") ? std::getenv("PATH") : "";
    if (!si::find_gnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  }
  void TearDown() override {
    ::setenv("PATH", saved_path.c_str(), 1);
    Scratch::TearDown();
  }
};

// Every nasty string arrives as the string ARG2, literally: gnuplot prints it back to a file,
// and nothing it could mean as a command is run.
TEST_F(Gnuplot, UserStringsAreArgumentsNeverCommands) {
  const fs::path dir = root / "out";
  const std::string script =
      "set terminal png size 200,100 noenhanced\n"
      "set output ARG1\n"
      "set print 'label.txt'\n"
      "print ARG2\n"
      "set title ARG2 noenhanced\n"
      "plot x title ARG2 noenhanced\n"
      "set output\n";
  for (const char* label : nasty) {
    fs::remove_all(dir);
    si::OutputDir out(dir);
    std::string msg;
    ASSERT_EQ(out.plot("plot.png", script, {label}, msg), si::PlotStatus::written)
        << label << ": " << msg;
    EXPECT_EQ(read(dir / "label.txt"), std::string(label) + "\n");
    std::set<std::string> left;
    for (const auto& e : fs::directory_iterator(dir)) left.insert(e.path().filename().string());
    EXPECT_EQ(left, (std::set<std::string>{"label.txt", "plot.png"})) << label;
  }
  for (const fs::path& where : {root, fs::current_path()})
    for (const auto& e : fs::recursive_directory_iterator(where))
      EXPECT_EQ(e.path().filename().string().find("PWNED"), std::string::npos) << e.path();
}

TEST_F(Gnuplot, AFailureIsSaidWithItsMessage) {
  const fs::path dir = root / "out";
  si::OutputDir out(dir);
  std::string msg;
  EXPECT_EQ(out.plot("plot.png", "set output ARG1\nthis_is_no_gnuplot_command\n", {}, msg),
            si::PlotStatus::failed);
  EXPECT_NE(msg.find("warning: gnuplot failed on plot.png: exit status"), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("this_is_no_gnuplot_command"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos);
  // Exit 0 but no PNG is a failure too; and nothing is left behind.
  EXPECT_EQ(out.plot("plot.png", "print 'nothing'\n", {}, msg), si::PlotStatus::failed);
  EXPECT_NE(msg.find("no PNG"), std::string::npos) << msg;
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST_F(Gnuplot, MissingIsANote) {
  ::setenv("PATH", "/nonexistent", 1);
  si::OutputDir out(root);
  std::string msg;
  EXPECT_EQ(out.plot("plot.png", "set output ARG1\n", {}, msg), si::PlotStatus::no_gnuplot);
  EXPECT_EQ(msg, "note: gnuplot is not installed (not on PATH); plot.png not written");
  EXPECT_TRUE(fs::is_empty(root));
}

// ---- --plot-format --------------------------------------------------------------------------

TEST(PlotFormat, NamesAndFiles) {
  EXPECT_EQ(si::parse_plot_format("png"), si::PlotFormat::png);
  EXPECT_EQ(si::parse_plot_format("pdf"), si::PlotFormat::pdf);
  EXPECT_EQ(si::parse_plot_format("svg"), si::PlotFormat::svg);
  for (const char* n : {"", "PNG", "gif", "png ", "svgz", "pdf;x"})
    EXPECT_FALSE(si::parse_plot_format(n)) << n;
  EXPECT_EQ(si::plot_file("sweep", si::PlotFormat::svg), "sweep.svg");
  EXPECT_EQ(si::plot_format_error("gif"),
            "option '--plot-format': unknown format 'gif'; the formats are png, pdf, svg");
}

TEST(PlotFormat, TheStyleIsFixedTextWithTheFormatsTerminal) {
  const std::string png = si::plot_head(si::PlotFormat::png, 1400, 1000);
  EXPECT_EQ(png.rfind("plot_format = 'png'\nplot_w = 1400\nplot_h = 1000\n", 0), 0u) << png;
  for (const char* want : {"pngcairo enhanced", "pdfcairo enhanced", "svg enhanced",
                           "set encoding utf8", "set linetype 1"})
    EXPECT_NE(png.find(want), std::string::npos) << want;
  EXPECT_EQ(si::plot_head(si::PlotFormat::svg, 10, 20).rfind("plot_format = 'svg'\n", 0), 0u);
  EXPECT_EQ(si::key_axis_label("impactor.mass"), "impactor.mass [M]");
  EXPECT_EQ(si::key_axis_label("string.tension"), "string.tension [M L T⁻²]");
  EXPECT_EQ(si::key_axis_label("no.such"), "no.such");
}

TEST_F(Gnuplot, EachFormatIsCheckedByItsFirstBytes) {
  const fs::path dir = root / "out";
  const si::Scene sc = si::default_scene();
  for (si::PlotFormat f : {si::PlotFormat::png, si::PlotFormat::pdf, si::PlotFormat::svg}) {
    fs::remove_all(dir);
    std::vector<std::string> messages;
    si::write_outputs(dir, false, sc, fake_outcome(), &messages, f);
    EXPECT_TRUE(messages.empty()) << (messages.empty() ? "" : messages[0]);
    const std::string name = si::plot_file("timeseries", f);
    EXPECT_TRUE(fs::exists(dir / name)) << name;
    const std::string head = read(dir / name).substr(0, 5);
    EXPECT_EQ(head, f == si::PlotFormat::png ? std::string("\x89PNG\r")
                    : f == si::PlotFormat::pdf ? std::string("%PDF-")
                                               : std::string("<?xml"))
        << name;
  }
  // A PNG where an SVG was asked for is a failure, named.
  si::OutputDir out(root / "mismatch");
  std::string msg;
  EXPECT_EQ(out.plot("x.svg", si::plot_head(si::PlotFormat::png, 100, 100) +
                                  "set output ARG1\nplot x\nset output\n",
                     {}, msg),
            si::PlotStatus::failed);
  EXPECT_NE(msg.find("exit status 0 but no SVG"), std::string::npos) << msg;
}

// ---- the files of a run ---------------------------------------------------------------------

TEST(SceneReport, OutputDirectory) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() /
                       ("stringimpact_report_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const si::Scene sc = si::default_scene();
  // A non-finite trace is refused before anything is created.
  si::Outcome badtrace = fake_outcome();
  badtrace.trace.u0[1] = INFINITY;
  EXPECT_THROW(si::write_outputs(dir, false, sc, badtrace), si::SolverError);
  EXPECT_FALSE(fs::exists(dir));

  const auto written = si::write_outputs(dir, false, sc, fake_outcome());
  EXPECT_GE(written.size(), 3u);
  EXPECT_TRUE(fs::exists(dir / "summary.json"));
  EXPECT_EQ(read(dir / "snapshot_0.csv"), "# t = 1\nx,u\n-1,0\n0,-0.5\n1,0\n");
  std::ifstream ts(dir / "timeseries.csv");
  std::string header;
  std::getline(ts, header);
  EXPECT_EQ(header, "t,u0,u0_dot,l,l_dot,contact_force,string_energy,point_energy");
  // Not empty now: refused without --force, accepted with it.
  try {
    si::check_output_dir(dir, false);
    ADD_FAILURE() << "accepted a non-empty directory";
  } catch (const si::SceneError& e) {
    EXPECT_EQ(e.key(), "--output");
  }
  EXPECT_NO_THROW(si::write_outputs(dir, true, sc, fake_outcome()));
  fs::remove_all(dir);
}
