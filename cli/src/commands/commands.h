// The subcommands. Each Add* function declares its options on `app` and, when its
// subcommand is the one parsed, sets `action` to the work to do; main() runs it after
// parsing, so that usage errors (exit 1) are told apart from failures of the work.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "identune/analysis/process_structure.h"
#include "identune/ident/csv_reader.h"
#include "identune/ident/model_comparison.h"
#include "identune/workflow/analyze.h"
#include "identune/workflow/choices.h"
#include "identune/workflow/export.h"
#include "identune/workflow/fit.h"
#include "identune/workflow/flag_names.h"
#include "identune/workflow/tune.h"

namespace identune::cli {

using Action = std::function<int()>;

void AddDataCommand(CLI::App& app, Action& action);
void AddSimulateCommand(CLI::App& app, Action& action);
void AddRunCommand(CLI::App& app, Action& action);
void AddFitCommand(CLI::App& app, Action& action);
void AddAnalyzeCommand(CLI::App& app, Action& action);
void AddTuneCommand(CLI::App& app, Action& action);
void AddExportCommand(CLI::App& app, Action& action);
void AddReportCommand(CLI::App& app, Action& action);
void AddMechanismCommand(CLI::App& app, Action& action);
void AddBatchCommand(CLI::App& app, Action& action);

/// The command line as typed (main() sets it), recorded in run.json.
std::string& CommandLine();

/// Option checks with one-line messages ("must be > 0, got -1").
extern const CLI::Validator kPositive;
extern const CLI::Validator kNonNegative;
/// The check of a flag that sets the settings field `field`, by its rule
/// (workflow/setting_rules.h): "must be in [1.0001, 100], got 0.5".
CLI::Validator Rule(std::string_view field);

/// The groups of options in a command's --help, in this order where a command has them:
/// what is read, the model fitted, the tuning, the loop simulated, the export, what is
/// written.
inline constexpr const char* kInputGroup = "Input";
inline constexpr const char* kModelGroup = "Model";
inline constexpr const char* kExportGroup = "Export";
inline constexpr const char* kOutputGroup = "Output";
/// What --structures auto fits, for the help of the commands that fit (fit, run, batch).
extern const char* const kCandidatesHelp;
/// Options declared after this call on `command` are listed under `group` in its --help.
void BeginGroup(CLI::App& command, const std::string& group);

/// --out FILE and --force (FILE may replace an existing file; without it the command
/// refuses, see RefuseToReplace in atomic_file.h). Returns --out, for ->required().
CLI::Option* AddOutputOptions(CLI::App& command, std::string& out, bool& force,
                              const std::string& description);

/// Options that break a library's rule, refused as a usage error of `command` (exit 1) in
/// the terms of its flags. `T` has `bool IsValid(std::string* why) const`.
template <typename T>
void RefuseInvalidOptions(const T& options, const std::string& command) {
  std::string why;
  if (!options.IsValid(&why)) {
    throw CLI::ValidationError(command, workflow::InFlagTerms(why, command));
  }
}

/// A string choice mapped to its enum at parse time: `->transform(Choice(kLoops))`. Any
/// other text is a usage error naming the choices ("'discrete' is not one of continuous,
/// sampled"); the help lists them.
template <typename E>
CLI::Validator Choice(const workflow::ChoiceTable<E>& table) {
  return CLI::Validator(
      [table](std::string& text) -> std::string {
        std::string why = workflow::ChoiceViolation(table, text);
        if (why.empty()) {
          for (const auto& [name, value] : table) {
            if (name == text) text = std::to_string(static_cast<int>(value));
          }
        }
        return why;
      },
      "{" + workflow::ChoiceNames(table) + "}");
}

/// An option taking one of `table`'s names into `value` (its current value the default).
template <typename E>
CLI::Option* AddChoice(CLI::App& command, const std::string& name, E& value,
                       const workflow::ChoiceTable<E>& table, const std::string& description) {
  return command.add_option(name, value, description)
      ->transform(Choice(table))
      ->default_str(workflow::NameOf(table, value));
}

/// The tuning options of `tune`, `run` and `batch`, declared once: the Ms, Mt and Mks
/// limits, the objective, the GA (Table 2), Ts, the objective's horizon and reference, N and
/// the bounds, the measurement filter, the constrained loop, --robust with its draws and
/// objective, the threads, the polish, the paper's baseline and the trade-off front. The
/// caller sets settings.Ts_given from the parsed --Ts and calls RefuseTuningCombination.
void AddTuningOptions(CLI::App& command, workflow::TuningSettings& settings);
/// The tuning settings that act only together (workflow::CheckTuningCombination), refused
/// as a usage error in the terms of the flags ("--tf: needs a measurement filter (--filter
/// 1 or 2)"). @throws CLI::ValidationError.
void RefuseTuningCombination(const workflow::TuningSettings& settings);

/// --time, --input, --output and --Ts: which CSV columns or .mat variables hold the recording.
/// `Ts_option` renames --Ts where the command's own --Ts means the controller's (run: --data-Ts).
void AddColumnOptions(CLI::App& command, ident::CsvOptions& options,
                      const char* Ts_option = "--Ts");

/// --structures LIST|auto and --orders N,...; the help states what auto fits.
void AddStructureOptions(CLI::App& command, workflow::StructureSettings& settings);

/// Declares FitSettings' options: --structures/--orders/--deadzone, --validation-fraction,
/// --max-delay-s, --robust-loss, --initial, --frf-segment and the column options (the
/// recording's sample time as `Ts_option`). Returns --validation-fraction, which fit's
/// --validate excludes.
CLI::Option* AddFitOptions(CLI::App& command, workflow::FitSettings& settings,
                           const char* Ts_option = "--Ts");

/// ComparisonOptionsOf, its refusals a usage error of `command` (exit 1) in the
/// terms of its flags. @throws CLI::ValidationError.
ident::ComparisonOptions ComparisonOptionsOf(const workflow::FitSettings& settings,
                                             bool validation_files, const std::string& command);

/// --type, --prefix, --umin, --umax and --Tt of `export` (and `batch --export`).
void AddExportOptions(CLI::App& command, workflow::ExportOptions& options);
/// --Ts of `export` (batch's --Ts is the tuning's, so it is declared apart).
void AddExportSampleTime(CLI::App& command, workflow::ExportOptions& options);

/// The loop options of `analyze` (and the Python identune.analyze): --Ts, --sampled (the
/// caller adds ->needs(--pid)), --horizon-s, --reference, --noise-sd, --seed and the load
/// disturbance.
void AddAnalyzeOptions(CLI::App& command, workflow::AnalyzeOptions& options);

/// --frf-segment L: the Welch segment length of the empirical frequency response [samples],
/// 0 (default) for the resolution rule; the help states the rule.
void AddFrfOption(CLI::App& command, int& segment_samples);

}  // namespace identune::cli
