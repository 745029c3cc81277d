// identune data info FILE: what a recording holds and what to watch out for before
// identifying a model from it.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "exit_codes.h"
#include "identune/ident/data_summary.h"
#include "identune/ident/mat_reader.h"
#include "identune/ident/recording_reader.h"
#include "identune/workflow/text_format.h"
#include "render/summary_printer.h"

namespace identune::cli {
namespace {

struct DataInfoOptions {
  std::string file;
  ident::CsvOptions columns;
};

// A .mat file's variables; true when those that --input and --output name are among them.
bool PrintMatVariables(const DataInfoOptions& options) {
  const std::vector<ident::MatVariable> variables = ident::ListMatVariables(options.file);
  fmt::print("{}", FormatMatVariables(options.file, variables));
  std::vector<std::string> missing;
  for (const std::string* selection :
       {&options.columns.input_column, &options.columns.output_column}) {
    const std::string_view name = ident::MatVariableName(*selection);
    const bool found = std::any_of(variables.begin(), variables.end(),
                                   [&](const ident::MatVariable& v) { return v.name == name; });
    if (!found && std::find(missing.begin(), missing.end(), name) == missing.end()) {
      missing.emplace_back(name);
    }
  }
  if (missing.empty()) return true;
  fmt::print("no recording summary: no variable '{}'; name the signals with --input and --output\n",
             fmt::join(missing, "' or '"));
  return false;
}

int RunDataInfo(const DataInfoOptions& options) {
  if (ident::RecordingFormatOf(options.file) == ident::RecordingFormat::kMat &&
      !PrintMatVariables(options)) {
    return kSuccess;
  }
  const ident::IoData data = ident::ReadRecording(options.file, options.columns);
  const ident::DataSummary summary = ident::Summarize(data);
  fmt::print("{}", FormatDataSummary(options.file, data, summary));
  return kSuccess;
}

}  // namespace

void AddDataCommand(CLI::App& app, Action& action) {
  CLI::App* data = app.add_subcommand("data", "Inspect recorded experiments");
  data->require_subcommand(1);
  auto options = std::make_shared<DataInfoOptions>();
  CLI::App* info = data->add_subcommand(
      "info", "Samples, Ts, signal ranges and the warnings to read before identifying");
  info->footer(
      workflow::Wrap("Example:\n"
                     "  identune data info datasets/paper-servo/data.csv"));
  info->add_option("FILE", options->file,
                   "Recording: CSV with a header row, or MATLAB .mat (its variables are listed)")
      ->required();
  AddColumnOptions(*info, options->columns);
  info->callback([&action, options] { action = [options] { return RunDataInfo(*options); }; });
}

}  // namespace identune::cli
