// identune analyze: is the loop stable, how robust is it, how does it track? Margins, Ms,
// Mt and the Nyquist verdict with the exact deadtime (analysis/loop_analysis.h), the
// plant's ultimate gain, and the sampled-data step response (design/closed_loop.h); with
// --sampled also the sampled loop at --Ts.
#include "identune/workflow/analyze.h"

#include <fmt/format.h>

#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "atomic_file.h"
#include "commands.h"
#include "exit_codes.h"
#include "identune/analysis/loop_analysis.h"
#include "identune/design/closed_loop.h"
#include "identune/design/input_compensator.h"
#include "identune/workflow/analysis_file.h"
#include "identune/workflow/export.h"
#include "identune/workflow/fit.h"
#include "identune/workflow/gains_file.h"
#include "identune/workflow/model_file.h"
#include "identune/workflow/read_file.h"
#include "identune/workflow/reference_profile.h"
#include "identune/workflow/text_format.h"
#include "identune/workflow/tune.h"
#include "render/analysis_printer.h"

namespace identune::cli {

namespace {

struct AnalyzeCommandOptions {
  std::string model;
  std::optional<int> order;
  std::string pid;
  workflow::AnalyzeOptions analysis;
  std::string out;
  bool force = false;  ///< --force: out may replace an existing file
  bool json = false;
};

int RunAnalyze(const AnalyzeCommandOptions& o) {
  RefuseToReplace(o.out, o.force);
  const workflow::Plant plant = workflow::ReadPlantFile(o.model, o.order);
  std::optional<design::PidGains> gains;
  std::optional<design::InputCompensator> compensator;
  if (!o.pid.empty()) {
    const workflow::GainsDocument document =
        workflow::ParseGainsDocument(workflow::ReadFile(o.pid), o.pid);
    gains = document.gains;
    compensator = workflow::RecordedCompensator(document);  // the controller as tuned
  }
  const workflow::AnalyzeStep step =
      workflow::Analyze(plant.model, gains, o.analysis, plant.input, compensator);
  const std::string text = workflow::FormatAnalysisFile(step);
  if (!o.out.empty()) WriteFileAtomically(o.out, text);
  if (o.json) {
    fmt::print("{}", text);
    return kSuccess;
  }
  fmt::print("{}", FormatAnalysis(step));
  if (!o.out.empty()) fmt::print("wrote {}\n", o.out);
  return kSuccess;
}

}  // namespace

void AddAnalyzeCommand(CLI::App& app, Action& action) {
  auto o = std::make_shared<AnalyzeCommandOptions>();
  workflow::AnalyzeOptions& a = o->analysis;
  CLI::App* command = app.add_subcommand(
      "analyze", "Stability, Ms/Mt, margins and the step response of a loop, deadtime exact");
  command->footer(workflow::Wrap(
      "With --pid the loop L = C G, else the plant alone (L = G). The deadtime is exact: "
      "e^(-j w theta) in every frequency response, the exact ZOH in the simulated loop. "
      "--sampled adds the loop closed by the discrete controller at --Ts around the ZOH "
      "plant.\n\n"
      "Examples:\n"
      "  identune analyze --model models.json --pid gains.json --sampled --out analysis.json\n"
      "  identune analyze --model plant.json"));
  BeginGroup(*command, kInputGroup);
  command->add_option("--model", o->model, "Plant: model file or models.json")->required();
  command->add_option("--order", o->order, "With a models.json: the order to use")
      ->check(Rule("order"));
  CLI::Option* pid = command->add_option(
      "--pid", o->pid, "Gains file {\"Kp\", \"Ti\", \"Td\", \"b\", \"N\"}; omit: L = G");
  AddAnalyzeOptions(*command, a);
  command->get_option("--sampled")->needs(pid);
  AddOutputOptions(*command, o->out, o->force, "Write analysis.json here");
  command->add_flag("--json", o->json, "Print the JSON instead of the table");
  command->callback([&action, o] { action = [o] { return RunAnalyze(*o); }; });
}

}  // namespace identune::cli
