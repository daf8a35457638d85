// app/validate_verb.cpp — the command line of `stringimpact validate`: its options, handed to
// validate_verb (app/validate.hpp), which runs the conformance cases and writes the table.
#include <memory>

#include "app/cli.hpp"
#include "app/validate.hpp"

namespace si = stringimpact;

namespace stringimpact::cli {

Verb add_validate(CLI::App& app) {
  auto va = std::make_shared<si::ValidateArgs>();
  CLI::App* val_cmd = app.add_subcommand(
      "validate", "every solver on every conformance case it supports, as one table");
  val_cmd->add_option("--solver", va->solvers, "a solver to validate (repeatable); default: all")
      ->allow_extra_args(false);
  val_cmd->add_flag("--json", va->json, "print the rows as one JSON list on stdout");
  val_cmd->add_flag("--quick", va->quick, "the quick variant: fewer scenes, --tol 1e-4");
  CLI::Option* val_out = val_cmd->add_option(
      "--output", va->output, "also write validate.csv, validate.json and plots to DIR");
  val_cmd->add_flag("--force", va->force, "allow --output into a non-empty directory")
      ->needs(val_out);
  add_plot_format_option(val_cmd, va->plot_format);
  val_cmd->add_flag("--progress", va->progress, "one line a (solver, case) on stderr");
  return {val_cmd, [va] { return si::validate_verb(*va); }};
}

}  // namespace stringimpact::cli
