// app/critical_verb.cpp — `stringimpact critical`: the values of one scene key where the
// contact duration jumps (find_jumps, app/critical.hpp), as a table or --json, with one solver
// for the whole scan.
#include <chrono>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/cli.hpp"
#include "app/critical.hpp"
#include "app/vary.hpp"

namespace si = stringimpact;

namespace stringimpact::cli {

namespace {

int critical(const VaryArgs& a) {
  si::Scene base;
  const si::SolverEntry* entry = nullptr;
  si::SolverOptions sopt;
  sopt.first_contact_only = true;  // only the first contact's duration is compared
  si::CriticalOptions copt;
  if (a.samples < 5)
    return fail(exit_input, "--samples must be >= 5, got " + std::to_string(a.samples));
  copt.samples = a.samples;
  std::string choice, note;
  if (int rc = prepare_vary(a, "critical", a.samples, base, entry, choice, note, sopt, copt);
      rc != exit_ok)
    return rc;

  std::vector<si::Jump> jumps;
  si::ScanStats st;
  ToleranceTally tally;
  const auto t0 = std::chrono::steady_clock::now();
  if (int rc = scan_guarded(*entry, scan_failure_note(*entry, choice), [&] {
        jumps = si::find_jumps(
            base, a.key, a.from, a.to,
            [&](const si::Scene& sc) {
              return solve_ended(*entry, sc, sopt, a.key, tally).contact.duration;
            },
            copt, &st);
      });
      rc != exit_ok)
    return rc;
  const std::string unmet = tally.warning();
  if (!unmet.empty()) std::cerr << "stringimpact: warning: " << unmet << "\n" << std::flush;
  const std::chrono::duration<double> dt = std::chrono::steady_clock::now() - t0;
  std::string text;
  try {
    if (a.json) {
      text = si::jumps_to_json(jumps, a.key, entry->name, choice).dump(2) + "\n";
    } else {
      text = "jumps of the contact duration in " + a.key + " over [" + num(st.first) + ", " +
             num(st.last) + "] (solver " + scan_solver_label(*entry, choice) + ", " +
             std::to_string(a.samples) +
             " samples, bracket <= " + num(copt.xtol) + " relative, smallest jump " +
             num(st.floor) + ")\n";
      text += si::jumps_table(jumps, a.key);
      std::ostringstream os;
      os << "  " << jumps.size() << " jump(s); " << st.evaluations << " solves ("
         << st.candidates << " intervals refined, " << st.rejected << " found smooth) in "
         << std::setprecision(3) << dt.count() << " s\n";
      text += os.str();
    }
  } catch (const nlohmann::json::exception& e) {
    return fail(exit_solver, std::string("bad number in the result: ") + e.what());
  }
  std::cout << text << std::flush;
  if (a.strict && !unmet.empty())
    return fail(exit_solver, "--strict: the tolerance was not met");
  return exit_ok;
}

}  // namespace

Verb add_critical(CLI::App& app) {
  auto ca = std::make_shared<VaryArgs>();
  CLI::App* cmd = app.add_subcommand(
      "critical", "find the values of a scene key where the contact duration jumps");
  add_vary_options(cmd, *ca, true);
  ca->xtol_opt = cmd->add_option(
      "--xtol", ca->xtol, "relative width of the final bracket on KEY; default: --tol");
  cmd->add_option("--samples", ca->samples, "coarse scan points over [A, B], >= 5")
      ->capture_default_str();
  ca->min_jump_opt = cmd->add_option(
      "--min-jump", ca->min_jump, "smallest jump reported; default: 10 * tol * max duration");
  cmd->add_flag("--json", ca->json, "print a JSON list on stdout");
  return {cmd, [ca] {
            ca->tol_set = ca->tol_opt->count() > 0;
            ca->from_set = ca->to_set = true;
            return critical(*ca);
          }};
}

}  // namespace stringimpact::cli
