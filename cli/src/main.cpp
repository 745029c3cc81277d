// identune: system identification and refined-PID design with exact deadtime.
// Exit codes (exit_codes.h): 0 success, 1 usage, 2 invalid input or data, 3 numerical
// failure; one line on stderr says what went wrong.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <exception>

#include "commands/commands.h"
#include "exit_codes.h"
#include "identune/analysis/error.h"

int main(int argc, char** argv) {
  using namespace identune::cli;
  CLI::App app{"identune: identify servo models with deadtime, tune a refined PID, export it"};
  app.set_version_flag("--version", std::string("identune ") + IDENTUNE_VERSION);
  app.require_subcommand(1);
  Action action;
  AddDataCommand(app, action);
  AddSimulateCommand(app, action);
  AddFitCommand(app, action);
  AddRunCommand(app, action);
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
  } catch (const identune::InvalidInput& e) {
    // Validation inside a subcommand's parse callback (e.g. a model file named there).
    fmt::print(stderr, "identune: {}\n", e.what());
    return kInvalidInput;
  }
  try {
    return action();
  } catch (const identune::InvalidInput& e) {
    fmt::print(stderr, "identune: {}\n", e.what());
    return kInvalidInput;
  } catch (const identune::FileError& e) {
    fmt::print(stderr, "identune: {}\n", e.what());
    return kInvalidInput;
  } catch (const std::exception& e) {
    fmt::print(stderr, "identune: internal error: {}\n", e.what());
    return kInternalError;
  }
}
