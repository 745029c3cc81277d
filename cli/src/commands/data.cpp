// identune data info FILE: what a recording holds and what to watch out for before
// identifying a model from it.
#include <fmt/format.h>

#include <memory>
#include <string>

#include "commands.h"
#include "exit_codes.h"
#include "identune/ident/data_summary.h"
#include "render/summary_printer.h"

namespace identune::cli {
namespace {

struct DataInfoOptions {
  std::string file;
  ident::CsvOptions columns;
};

int RunDataInfo(const DataInfoOptions& options) {
  const ident::IoData data = ident::ReadCsv(options.file, options.columns);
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
  info->add_option("FILE", options->file, "Recording (CSV with a header row)")->required();
  AddColumnOptions(*info, options->columns);
  info->callback([&action, options] { action = [options] { return RunDataInfo(*options); }; });
}

}  // namespace identune::cli
