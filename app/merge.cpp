// app/merge.cpp — `stringimpact merge OUTDIR PARTDIR...`: the shards of one sweep (each a
// `sweep --shard I/N` part directory, with its manifest and journal) checked to be one sweep,
// all there and complete, and joined into what the unsharded sweep writes.
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/cli.hpp"
#include "app/points.hpp"
#include "app/plugins.hpp"
#include "app/sweep_dir.hpp"
#include "app/vary.hpp"

namespace si = stringimpact;

namespace stringimpact::cli {

namespace {

struct MergeArgs {
  std::string output;
  std::vector<std::string> parts;
  bool force = false, progress = false, strict = false;
  int jobs = 0;
  bool jobs_set = false;
};

// The sweep's arguments as the manifest's "inputs" gave them.
VaryArgs args_from_inputs(const nlohmann::json& in) {
  VaryArgs a;
  a.scene_path = in.at("scene_path").get<std::string>();
  if (!in.at("scene_text").is_null()) a.scene_text = in["scene_text"].get<std::string>();
  a.sets = in.at("sets").get<std::vector<std::string>>();
  a.solver = in.at("solver").get<std::string>();
  if (!in.at("tol").is_null()) {
    a.tol = in["tol"].get<double>();
    a.tol_set = true;
  }
  a.grid = in.at("grid").get<std::vector<std::string>>();
  a.key = in.at("vary").get<std::string>();
  a.from = in.at("from").get<double>();
  a.to = in.at("to").get<double>();
  a.points = in.at("points").get<int>();
  a.x_scale = in.at("x_scale").get<double>();
  a.x_label = in.at("x_label").get<std::string>();
  a.plot_format = in.value("plot_format", std::string("png"));  // absent before --plot-format
  a.from_set = a.to_set = !a.key.empty();
  a.shard_from_env = false;
  return a;
}

nlohmann::json read_manifest(const std::string& dir) {
  if (!holds_sweep_manifest(dir))
    throw si::SceneError("merge", "'" + dir + "' holds no " + manifest_name +
                                      " (not the output of `sweep --shard I/N`)");
  try {
    return nlohmann::json::parse(read_text((std::filesystem::path(dir) / manifest_name).string()));
  } catch (const nlohmann::json::exception& e) {
    throw si::SceneError("merge", "'" + dir + "/" + manifest_name + "' does not parse: " + e.what());
  }
}

// Every part is a shard of the sweep `s` describes, all N shards once each, each complete:
// their records into `records`. Throws SceneError("merge", reason).
void collect_parts(const MergeArgs& m, const SweepSetup& s,
                   std::vector<std::optional<si::PointRecord>>& records) {
  std::vector<std::string> owner;
  for (const std::string& part : m.parts) {
    const nlohmann::json there = read_manifest(part);
    const nlohmann::json sh = there.value("shard", nlohmann::json());
    if (!sh.is_object())
      throw si::SceneError("merge", "'" + part + "' is a whole sweep, not a shard (run without "
                                                 "--shard or a job array)");
    const si::Shard shard{sh.at("index").get<int>(), sh.at("count").get<int>()};
    if (owner.empty()) owner.assign(static_cast<std::size_t>(shard.count), "");
    nlohmann::json here = s.manifest;
    here["shard"] = sh;
    if (const std::string diff = manifest_difference(here, there); !diff.empty())
      throw si::SceneError("merge", "'" + part + "' is not a shard of the same sweep as '" +
                                        m.parts[0] + "': " + diff);
    if (shard.count != static_cast<int>(owner.size()))
      throw si::SceneError("merge", "'" + part + "' is shard " + shard.text() + ", '" +
                                        m.parts[0] + "' one of " + std::to_string(owner.size()));
    std::string& o = owner[static_cast<std::size_t>(shard.index - 1)];
    if (!o.empty())
      throw si::SceneError("merge", "shard " + shard.text() + " is given twice: '" + o +
                                        "' and '" + part + "'");
    o = part;
    const si::JournalContents j = si::read_journal(
        std::filesystem::path(part) / journal_name,
        [&](std::size_t i) { return i < s.points && shard.owns(i); });
    std::size_t want = 0;
    for (std::size_t i = 0; i < s.points; ++i) want += shard.owns(i);
    if (j.records.size() != want)
      throw si::SceneError("merge", "'" + part + "' (shard " + shard.text() + ") has " +
                                        std::to_string(j.records.size()) + " of its " +
                                        std::to_string(want) + " points; rerun that shard "
                                        "with the same arguments to finish it");
    for (const auto& r : j.records) records[r.index] = r;
  }
  std::string missing;
  for (std::size_t k = 0; k < owner.size(); ++k)
    if (owner[k].empty())
      missing += (missing.empty() ? "" : ", ") + std::to_string(k + 1) + "/" +
                 std::to_string(owner.size());
  if (!missing.empty()) throw si::SceneError("merge", "shard(s) " + missing + " missing");
}

// The plugins the parts were computed with (the manifest's "inputs"."plugins") that no loaded
// plugin of the same name, version and digest provides: "" when none is missing.
std::string missing_plugins(const nlohmann::json& inputs) {
  std::string out;
  for (const nlohmann::json& p : inputs.value("plugins", nlohmann::json::array())) {
    bool loaded = false;
    for (const si::LoadedPlugin& l : si::loaded_plugins())
      loaded = loaded || (l.name == p.value("name", "") &&
                          l.plugin_version == p.value("version", "") &&
                          l.digest == p.value("digest", ""));
    if (loaded) continue;
    out += "\n  plugin '" + p.value("name", "") + "' version " + p.value("version", "") + " (" +
           p.value("digest", "") + "), built as " + p.value("file", "") +
           ": load it with `stringimpact --plugin FILE merge ...` (or STRINGIMPACT_PLUGINS)";
  }
  return out;
}

int merge(const MergeArgs& m) {
  VaryArgs a;
  try {
    const nlohmann::json inputs = read_manifest(m.parts.at(0)).at("inputs");
    if (const std::string miss = missing_plugins(inputs); !miss.empty())
      return fail(exit_input, "merge: '" + m.parts[0] + "' was computed by solver '" +
                                  inputs.value("solver", "") + "' of a plugin that is not loaded:" +
                                  miss);
    a = args_from_inputs(inputs);
  } catch (const si::SceneError& e) {
    return fail(exit_input, describe(e));
  } catch (const nlohmann::json::exception& e) {
    return fail(exit_input, "merge: the manifest of '" + m.parts[0] + "' is not complete: " +
                                e.what());
  }
  a.output = m.output;
  a.force = m.force;
  a.progress = m.progress;
  a.strict = m.strict;
  a.jobs = m.jobs;
  a.jobs_set = m.jobs_set;
  SweepSetup s;
  if (int rc = prepare_sweep(a, s); rc != exit_ok) return rc;
  std::vector<std::optional<si::PointRecord>> records(s.points);
  SweepDir d;
  try {
    collect_parts(m, s, records);
    open_sweep_dir(a, s, d);
    std::string journal;
    for (const auto& r : records) journal += si::journal_line(*r);
    for (const auto& [v, r] : d.bisections) journal += si::journal_line(r);  // a previous merge's
    d.out->write(journal_name, journal);
    d.records = std::move(records);
  } catch (const si::SceneError& e) {
    return fail(exit_input, describe(e));
  } catch (const nlohmann::json::exception& e) {
    return fail(exit_input, std::string("merge: a manifest is not complete: ") + e.what());
  }
  return finish_sweep_dir(a, s, d, std::chrono::steady_clock::now());
}

}  // namespace

Verb add_merge(CLI::App& app) {
  auto ma = std::make_shared<MergeArgs>();
  CLI::App* cmd = app.add_subcommand(
      "merge", "join the shards of a sweep (the --shard I/N part directories) into OUTDIR");
  cmd->add_option("outdir", ma->output, "the output directory, as sweep --output")->required();
  cmd->add_option("parts", ma->parts, "the part directories, one per shard")->required();
  cmd->add_flag("--force", ma->force, "allow a non-empty OUTDIR");
  CLI::Option* jobs = cmd->add_option("--jobs", ma->jobs, "threads for the jumps' bisections");
  cmd->add_flag("--progress", ma->progress, "report progress on stderr");
  cmd->add_flag("--strict", ma->strict, "exit 3 if the tolerance was not met at some value");
  return {cmd, [ma, jobs] {
            ma->jobs_set = jobs->count() > 0;
            if (ma->jobs_set && ma->jobs < 1)
              return fail(exit_input, "--jobs must be >= 1, got " + std::to_string(ma->jobs));
            return merge(*ma);
          }};
}

}  // namespace stringimpact::cli
