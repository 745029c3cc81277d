// identune export: tuned gains become what the firmware runs, a C99 header
// (design/firmware_header.h) or the same coefficients as JSON, with where the numbers came
// from: model, tuning settings, the loop's exact-deadtime analysis, Ts and the gains.
#include "identune/workflow/export.h"

#include <fmt/format.h>

#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "atomic_file.h"
#include "commands.h"
#include "exit_codes.h"
#include "identune/analysis/error.h"
#include "identune/analysis/loop_analysis.h"
#include "identune/design/firmware_header.h"
#include "identune/design/input_compensator.h"
#include "identune/workflow/analyze.h"
#include "identune/workflow/export_file.h"
#include "identune/workflow/fit.h"
#include "identune/workflow/gains_file.h"
#include "identune/workflow/json_util.h"
#include "identune/workflow/model_file.h"
#include "identune/workflow/text_format.h"
#include "identune/workflow/tune.h"

namespace identune::cli {

namespace {

struct ExportCommandOptions {
  std::string gains;
  std::string model;  ///< --model: the plant whose input characteristic sets the compensator
  workflow::ExportOptions exported;
  workflow::ExportFormat format = workflow::ExportFormat::kC;
  std::string out;
  bool force = false;  ///< --force: out may replace an existing file
};

int RunExport(const ExportCommandOptions& o) {
  RefuseToReplace(o.out, o.force);
  const workflow::ExportStep step = workflow::ExportGainsFile(o.gains, o.model, o.exported);
  if (!step.note.empty()) fmt::print(stderr, "identune: note: {}\n", step.note);
  WriteFileAtomically(o.out, o.format == workflow::ExportFormat::kC
                                 ? workflow::FormatExportHeader(step)
                                 : workflow::FormatExportJson(step));
  fmt::print("wrote {} ({} {}, Ts {} s)\n", o.out,
             o.format == workflow::ExportFormat::kC ? "C header" : "JSON",
             workflow::RealTypeName(step.real_type), workflow::FormatNumber(step.Ts));
  return kSuccess;
}

}  // namespace

void AddExportCommand(CLI::App& app, Action& action) {
  auto o = std::make_shared<ExportCommandOptions>();
  workflow::ExportOptions& e = o->exported;
  CLI::App* c = app.add_subcommand(
      "export", "Write tuned gains as a C99 header (or JSON) that runs the simulated controller");
  c->footer(workflow::Wrap(
      "The header needs only <float.h>, compiles as C and C++ and defines PREFIX_pid_reset "
      "and PREFIX_pid_step, which run exactly the discrete controller that tune and analyze "
      "simulated (in double, bit for bit; compile the firmware without floating-point "
      "contraction, -ffp-contract=off).\n\n"
      "Examples:\n"
      "  identune export gains.json --out pid_gains.h\n"
      "  identune export gains.json --type double --prefix motor1 --umin -12 --umax 12 "
      "--out motor1_pid.h"));
  c->add_option("GAINS", o->gains, "Gains file (gains.json from identune tune, or hand-written)")
      ->required();
  AddExportSampleTime(*c, e);
  c->add_option("--format", o->format, "c: a header; json: the coefficients for run-time loading")
      ->transform(Choice(workflow::kExportFormats))
      ->default_str("c");
  c->add_option("--model", o->model,
                "Model file whose input characteristic (dead zone, offset) sets the header's "
                "dead-zone compensator (default: the gains file's compensator, if any)");
  AddExportOptions(*c, e);
  AddOutputOptions(*c, o->out, o->force, "Output file")->required();
  c->callback([&action, o] { action = [o] { return RunExport(*o); }; });
}

}  // namespace identune::cli
