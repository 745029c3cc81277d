// identune tune: the paper's GA for the refined PID under an Ms limit (design/pid_tuner.h),
// with the classical rules as baselines and, with --robust, one controller for several
// models. Writes gains.json (the file `analyze --pid` and `export` read).
#include "identune/workflow/tune.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "atomic_file.h"
#include "commands.h"
#include "exit_codes.h"
#include "identune/analysis/error.h"
#include "identune/analysis/process_model.h"
#include "identune/analysis/random.h"
#include "identune/design/input_compensator.h"
#include "identune/design/pid_tuner.h"
#include "identune/design/tuning_rules.h"
#include "identune/ident/model_draws.h"
#include "identune/workflow/analyze.h"
#include "identune/workflow/export.h"
#include "identune/workflow/fit.h"
#include "identune/workflow/flag_names.h"
#include "identune/workflow/gains_json.h"
#include "identune/workflow/model_file.h"
#include "identune/workflow/models_file.h"
#include "identune/workflow/reference_profile.h"
#include "identune/workflow/text_format.h"
#include "progress_bar.h"
#include "render/tuning_printer.h"

namespace identune::cli {

namespace {

struct TuneCommandOptions {
  std::string model;
  std::optional<int> order;
  workflow::TuningSettings settings;
  std::string out;
  bool force = false;  ///< --force: out may replace an existing file
  bool json = false;
};

int RunTune(const TuneCommandOptions& o) {
  RefuseToReplace(o.out, o.force);
  const workflow::TuneStep step = [&o] {
    ProgressBar bar("tune", o.settings.tuning.ga.generations);
    ProgressBar sweep("trade-off", o.settings.tradeoff_points);
    return workflow::TuneModelFile(o.model, o.order, o.settings,
                                   TuningStatus(bar, o.settings.tuning.objective),
                                   TradeoffStatus(sweep, bar));
  }();
  if (!step.result.IsSolutionUsable()) {
    fmt::print(stderr, "identune: {}\n", workflow::InFlagTerms(step.result.message));
    return kNumericalFailure;
  }
  const std::string gains = workflow::FormatGainsFile(step);
  if (!o.out.empty()) WriteFileAtomically(o.out, gains);
  if (o.json) {
    fmt::print("{}", gains);
    return kSuccess;
  }
  fmt::print("{}", FormatTuning(step));
  if (!o.out.empty()) fmt::print("wrote {}\n", o.out);
  return kSuccess;
}

}  // namespace

void AddTuneCommand(CLI::App& app, Action& action) {
  auto o = std::make_shared<TuneCommandOptions>();
  CLI::App* c = app.add_subcommand(
      "tune", "Tune the refined PID by the paper's genetic algorithm under an Ms limit");
  c->footer(workflow::Wrap(
      "Minimises the ISE of the sampled closed loop's step response (Eq. 14: the refined PID "
      "of Eqs. 10-13, the plant's exact ZOH with its deadtime) over Kp, Ti, Td and b within "
      "bounds from the plant's ultimate gain and period (Eq. 15), every candidate held to "
      "Nyquist stability and Ms <= --ms (Eq. 17), by the paper's genetic algorithm (Table 2), "
      "then polished locally. Baselines (Ziegler-Nichols, SIMC, AMIGO) are printed beside it. "
      "Writes gains.json for export, analyze and report.\n\n"
      "Examples:\n"
      "  identune tune --model models.json --out gains.json\n"
      "  identune tune --model models.json --ms 1.3 --Ts 0.001 --compare-paper\n"
      "  identune tune --model models.json --robust --robust-samples 20"));
  BeginGroup(*c, kInputGroup);
  c->add_option("--model", o->model, "Plant: model file or models.json")->required();
  c->add_option("--order", o->order, "With a models.json: the order to use")->check(Rule("order"));
  AddTuningOptions(*c, o->settings);
  AddOutputOptions(*c, o->out, o->force, "Write gains.json here");
  c->add_flag("--json", o->json, "Print the JSON instead of the table");
  c->callback([&action, o, c] {
    o->settings.Ts_given = c->count("--Ts") > 0;
    RefuseTuningCombination(o->settings);
    action = [o] { return RunTune(*o); };
  });
}

}  // namespace identune::cli
