// identune run: the main job. At this stage of the project it loads a recording (the
// shipped default unless a file is given), summarises it, fits and compares models of
// orders 1-3 (as `identune fit`), and simulates a reference model on the recorded input:
// the default recording's true model, or --model. Later stages add tuning, analysis,
// export and the report (see the README).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "commands.h"
#include "comparison_printer.h"
#include "default_dataset.h"
#include "exit_codes.h"
#include "identune/analysis/discretization.h"
#include "identune/analysis/simulation.h"
#include "identune/analysis/step_info.h"
#include "identune/ident/data_summary.h"
#include "identune/ident/fit_metrics.h"
#include "identune/ident/model_comparison.h"
#include "model_file.h"
#include "summary_printer.h"
#include "text_format.h"

namespace identune::cli {
namespace {

struct RunOptions {
  std::string file;   // empty: the embedded default recording
  std::string model;  // empty: the embedded model when the recording is the default
  ident::CsvOptions columns;
};

void PrintModelResponse(const analysis::TransferFunction& g, const std::string& model_name,
                        const ident::IoData& data) {
  fmt::print("\nreference model ({}):\n  G(s) = {}\n", model_name, FormatTransferFunction(g));
  std::string poles;
  for (const auto& p : g.Poles()) {
    if (p.imag() < 0) continue;  // print each conjugate pair once
    poles += p.imag() == 0
                 ? fmt::format(" {}", FormatNumber(p.real()))
                 : fmt::format(" {}+-{}j", FormatNumber(p.real()), FormatNumber(p.imag()));
  }
  const auto K = g.StaticGain();
  fmt::print("  static gain {}, poles [rad/s]:{}, deadtime {} s = {} samples\n",
             K ? FormatNumber(*K) : "none (integrator)", poles, FormatNumber(g.delay_s()),
             FormatNumber(g.delay_s() / data.Ts()));

  const analysis::SampledPlant plant(g, data.Ts());
  // The recording may start at rest or at the equilibrium of its first input; take the one
  // that the first output samples agree with. (Fitting estimates the initial state.)
  analysis::InitialState start;
  if (K) {
    const std::size_t head = std::min<std::size_t>(10, data.size());
    double y0 = 0.0;
    for (std::size_t k = 0; k < head; ++k) y0 += data.y()[k] / static_cast<double>(head);
    const double equilibrium = *K * data.u().front();
    if (std::abs(y0 - equilibrium) < std::abs(y0)) {
      start.u_before = data.u().front();
      start.x = analysis::SteadyState(plant, start.u_before);
    }
  }
  const std::vector<double> y_model = analysis::Simulate(plant, data.u(), start);
  double square = 0.0;
  for (std::size_t k = 0; k < y_model.size(); ++k) {
    square += (data.y()[k] - y_model[k]) * (data.y()[k] - y_model[k]);
  }
  fmt::print("  simulated on the recorded input: fit {:.2f} % (NRMSE), residual RMS {}\n",
             ident::FitPercent(data.y(), y_model),
             FormatNumber(std::sqrt(square / static_cast<double>(y_model.size()))));

  if (!K) return;
  // Step response over about five settling times of the slowest pole, sampled at Ts.
  double slowest = 0.0;
  for (const auto& p : g.Poles()) slowest = std::max(slowest, 1.0 / std::max(1e-12, -p.real()));
  const double horizon_s = g.delay_s() + 8.0 * slowest;
  const auto samples = static_cast<std::size_t>(std::ceil(horizon_s / data.Ts())) + 1;
  const std::vector<double> step = analysis::StepResponse(g, data.Ts(), samples);
  const analysis::StepInfo info = analysis::ComputeStepInfo(step, data.Ts(), *K);
  auto optional_s = [](const std::optional<double>& v) {
    return v ? FormatNumber(*v) + " s" : std::string("not reached");
  };
  fmt::print("  unit step: rise time {} (10-90 %), settling time {} (2 %), overshoot {} %\n",
             optional_s(info.rise_time_s), optional_s(info.settling_time_s),
             FormatNumber(info.overshoot_percent));
  fmt::print("  {:>10} {:>12}\n", "t [s]", "y");
  const std::size_t rows = 10;
  for (std::size_t r = 0; r <= rows; ++r) {
    const std::size_t k = r * (samples - 1) / rows;
    fmt::print("  {:>10} {:>12}\n", FormatNumber(static_cast<double>(k) * data.Ts()),
               FormatNumber(step[k]));
  }
}

int RunMainJob(const RunOptions& options) {
  const bool default_data = options.file.empty();
  const std::string source = default_data ? std::string(kDefaultDatasetName) : options.file;
  const ident::IoData data = default_data
                                 ? ident::ParseCsv(DefaultDatasetCsv(), source, options.columns)
                                 : ident::ReadCsv(options.file, options.columns);
  fmt::print("{}", FormatDataSummary(source, data, ident::Summarize(data)));
  fmt::print("\nidentification (orders 1-3, last 30 % of the record held out):\n");
  const ident::Comparison comparison = ident::FitAndCompare({data}, {});
  fmt::print("{}", FormatComparison(comparison, {data}));

  int exit_code = kSuccess;
  if (!comparison.models[comparison.selected_index].fit.converged) exit_code = kNumericalFailure;
  if (!options.model.empty()) {
    PrintModelResponse(ReadModelFile(options.model), options.model, data);
  } else if (default_data) {
    PrintModelResponse(ParseModel(DefaultModelJson(), kDefaultModelName),
                       std::string(kDefaultModelName), data);
  } else {
    fmt::print("\nno reference model: give one with --model MODEL.json to compare it with {}\n",
               source);
  }
  return exit_code;
}

}  // namespace

void AddRunCommand(CLI::App& app, Action& action) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* command = app.add_subcommand(
      "run", "The main job on a recording (default: the shipped paper-servo recording)");
  command->add_option("DATA", options->file, "Recording (CSV); omit for the shipped default");
  command->add_option("--model", options->model,
                      "Reference model to simulate on the recorded input");
  AddColumnOptions(*command, options->columns);
  command->callback([&action, options] { action = [options] { return RunMainJob(*options); }; });
}

}  // namespace identune::cli
