// identune simulate: the response of a model (its linear part behind its input offset and
// dead zone, when the model file has them) to a designed or recorded input, with
// optional measurement noise, written as a recording (time,u,y) that every other command
// reads. This is how the shipped default dataset was made (datasets/README.md).
#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "atomic_file.h"
#include "commands.h"
#include "exit_codes.h"
#include "identune/analysis/error.h"
#include "identune/analysis/simulation.h"
#include "identune/ident/excitation.h"
#include "identune/ident/recording_reader.h"
#include "identune/workflow/csv_writer.h"
#include "identune/workflow/model_file.h"
#include "identune/workflow/text_format.h"

namespace identune::cli {
namespace {

struct SimulateOptions {
  std::string model;
  std::optional<int> order;
  std::string signal;  ///< steps, prbs or a CSV file
  std::string out;
  bool force = false;
  ident::ExcitationOptions excitation;
  std::string levels = "0:5";
  double noise_sd = 0.0;
  std::string input_column = "u";
  std::string time_column = "time";
};

// "LOW:HIGH" -> the excitation's levels; a usage error otherwise.
void ParseLevels(const std::string& text, ident::ExcitationOptions& excitation) {
  const auto colon = text.find(':');
  auto parse = [&](std::string_view part, double& value) {
    const auto result = std::from_chars(part.data(), part.data() + part.size(), value);
    return result.ec == std::errc() && result.ptr == part.data() + part.size();
  };
  const std::string_view all(text);
  if (colon == std::string::npos || !parse(all.substr(0, colon), excitation.low) ||
      !parse(all.substr(colon + 1), excitation.high) || !(excitation.low < excitation.high)) {
    throw CLI::ValidationError("--levels", "'" + text + "' is not LOW:HIGH with LOW < HIGH");
  }
}

int RunSimulate(SimulateOptions options) {
  RefuseToReplace(options.out, options.force);
  const workflow::Plant model = workflow::ReadPlantFile(options.model, options.order);
  std::vector<double> u;
  double Ts = options.excitation.Ts;
  if (options.signal == "steps" || options.signal == "prbs") {
    u = options.signal == "steps" ? ident::MultiLevelSteps(options.excitation)
                                  : ident::Prbs(options.excitation);
  } else {
    // Only the input column is needed: reading it as both signals reuses the reader's
    // checks (numbers, uniform sampling) without demanding an output column.
    ident::CsvOptions columns;
    columns.time_column = options.time_column;
    columns.input_column = options.input_column;
    columns.output_column = options.input_column;
    const ident::IoData recording = ident::ReadRecording(options.signal, columns);
    u = recording.u();
    Ts = recording.Ts();
  }
  // The linear part is driven through the model's input characteristic, v = dz(u - u0)
  // (input_map.h); the file records u, what the drive was commanded.
  std::vector<double> v(u.size());
  for (std::size_t k = 0; k < u.size(); ++k) v[k] = model.input(u[k]);
  const analysis::SampledPlant plant(model.model, Ts);
  std::vector<double> y = analysis::Simulate(plant, v);
  for (std::size_t k = 0; k < y.size(); ++k) {
    if (!std::isfinite(y[k])) {
      fmt::print(stderr,
                 "identune: {}: the response overflows at t = {} s (the model is unstable); "
                 "nothing written: shorten --duration or check the model\n",
                 options.model, workflow::FormatNumber(static_cast<double>(k) * Ts));
      return kNumericalFailure;
    }
  }
  ident::AddGaussianNoise(y, options.noise_sd, options.excitation.seed);
  std::vector<double> time(u.size());
  // With a whole sampling rate (Ts = 1 ms: 1000 Hz), k / rate is the double nearest the
  // decimal time and prints short ("0.009", where 9 * 0.001 prints "0.009000000000000001").
  const double rate = std::round(1.0 / Ts);
  const bool whole_rate = std::abs(rate * Ts - 1.0) < 1e-12;
  for (std::size_t k = 0; k < time.size(); ++k) {
    time[k] = whole_rate ? static_cast<double>(k) / rate : static_cast<double>(k) * Ts;
  }
  WriteFileAtomically(options.out, workflow::FormatCsv({{"time", time}, {"u", u}, {"y", y}}));
  fmt::print(stderr, "wrote {}: {} samples at Ts {} s\n", options.out, u.size(), Ts);
  return kSuccess;
}

}  // namespace

void AddSimulateCommand(CLI::App& app, Action& action) {
  auto options = std::make_shared<SimulateOptions>();
  CLI::App* command = app.add_subcommand(
      "simulate", "Simulate a model's response to a designed or recorded input (writes time,u,y)");
  command->footer(workflow::Wrap(
      "Examples:\n"
      "  identune simulate --model plant.json --signal steps --duration 60 --out steps.csv\n"
      "  identune simulate --model models.json --signal recorded.csv --out replay.csv"));
  BeginGroup(*command, kInputGroup);
  command
      ->add_option("--model", options->model,
                   "Model file: {\"num\", \"den\", \"delay_s\"} or a models.json from fit")
      ->required();
  command->add_option("--order", options->order, "With a models.json: the order to use")
      ->check(CLI::Range(1, 3));
  command
      ->add_option(
          "--signal", options->signal,
          "The input signal: steps (multi-level random steps), prbs (maximum-length "
          "binary sequence) or a recording (CSV, or MATLAB .mat) whose input column or variable "
          "drives the model")
      ->required();
  AddOutputOptions(*command, options->out, options->force, "Output CSV (time,u,y)")->required();
  command->add_option("--Ts", options->excitation.Ts, "Sample time [s] of steps/prbs")
      ->check(kPositive)
      ->capture_default_str();
  command->add_option("--duration", options->excitation.duration_s, "Length [s] of steps/prbs")
      ->check(kPositive)
      ->capture_default_str();
  command->add_option("--levels", options->levels, "LOW:HIGH input range of steps/prbs")
      ->capture_default_str();
  command->add_option("--hold", options->excitation.hold_s, "Hold time [s] of each level or bit")
      ->check(kPositive)
      ->capture_default_str();
  command
      ->add_option("--noise-sd", options->noise_sd,
                   "Standard deviation of white Gaussian noise added to y")
      ->check(kNonNegative)
      ->capture_default_str();
  command->add_option("--seed", options->excitation.seed, "Seed of the input and the noise")
      ->capture_default_str();
  command
      ->add_option("--input-column", options->input_column,
                   "Input column or variable when --signal is a file")
      ->capture_default_str();
  command
      ->add_option("--time-column", options->time_column,
                   "Time column or variable when --signal is a file")
      ->capture_default_str();
  command->callback([&action, options] {
    ParseLevels(options->levels, options->excitation);
    RefuseInvalidOptions(options->excitation, "simulate");
    action = [options] { return RunSimulate(*options); };
  });
}

}  // namespace identune::cli
