// identune: system identification and refined-PID design with exact deadtime.
// Exit codes (exit_codes.h): 0 success, 1 usage, 2 invalid input or data, 3 numerical
// failure; one line on stderr says what went wrong.
#include <fmt/format.h>
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>

#include "atomic_file.h"
#include "commands/commands.h"
#include "exit_codes.h"
#include "identune/analysis/error.h"
#include "identune/workflow/flag_names.h"
#include "solver_log.h"

namespace identune::cli {
namespace {

int Main(int argc, char** argv) {
  // Fits of long records allocate and free Jacobians of many MB per solver stage. Keep
  // freed memory in the heap for reuse instead of returning it to the system: touching
  // fresh pages is what made long fits slow (see README, Performance).
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  InstallInterruptHandlers();
  CLI::App app{"identune: identify servo models with deadtime, tune a refined PID, export it"};
  app.set_version_flag("--version", std::string("identune ") + IDENTUNE_VERSION);
  app.require_subcommand(1);
  app.footer(
      "Run 'identune COMMAND --help' for a command's options, grouped, and examples.\n"
      "Exit codes: 0 success, 1 usage error, 2 invalid input or data, 3 numerical failure,\n"
      "70 internal error, 130/143 interrupted.");
  // The solver's own log (Ceres through glog) stays off the terminal unless asked for.
  bool verbose = false;
  app.add_flag("--verbose", verbose,
               "Also print the solver's own log (Ceres, through glog) on stderr; so does the "
               "environment variable IDENTUNE_LOG=1");
  app.fallthrough();  // --verbose after the subcommand too
  RouteSolverLog(false);
  for (int i = 0; i < argc; ++i) CommandLine() += (i > 0 ? " " : "") + std::string(argv[i]);
  Action action;
  // Listed in --help in this order: the main job, its steps, then the other tools.
  AddRunCommand(app, action);
  AddFitCommand(app, action);
  AddTuneCommand(app, action);
  AddAnalyzeCommand(app, action);
  AddExportCommand(app, action);
  AddReportCommand(app, action);
  AddBatchCommand(app, action);
  AddDataCommand(app, action);
  AddSimulateCommand(app, action);
  AddMechanismCommand(app, action);
  // The subcommand that was given, for messages in its own flags' terms.
  auto command = [&app] {
    const auto parsed = app.get_subcommands();
    return parsed.empty() ? std::string() : parsed.front()->get_name();
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "identune: {}\n", e.what());
    fmt::print(stderr, "Run 'identune --help' or 'identune COMMAND --help' for usage.\n");
    return kUsageError;
  } catch (const InvalidInput& e) {
    // Validation inside a subcommand's parse callback (e.g. a model file named there).
    fmt::print(stderr, "identune: {}\n", workflow::InFlagTerms(e.what(), command()));
    return kInvalidInput;
  }
  if (verbose) RouteSolverLog(true);
  try {
    return action();
  } catch (const InvalidInput& e) {
    fmt::print(stderr, "identune: {}\n", workflow::InFlagTerms(e.what(), command()));
    return kInvalidInput;
  } catch (const FileError& e) {
    fmt::print(stderr, "identune: {}\n", e.what());
    return kInvalidInput;
  } catch (const std::exception& e) {
    fmt::print(stderr, "identune: internal error: {}\n", e.what());
    return kInternalError;
  }
}

}  // namespace
}  // namespace identune::cli

int main(int argc, char** argv) {
  // Whatever escapes Main (an allocation failure while the commands are declared, say) is
  // still a one-line message and the internal-error exit code, never an abort.
  try {
    return identune::cli::Main(argc, argv);
  } catch (...) {
    std::fputs("identune: internal error\n", stderr);
    return identune::cli::kInternalError;
  }
}
