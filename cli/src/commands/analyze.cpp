// identune analyze: is the loop stable, how robust is it, how does it track? Margins, Ms,
// Mt and the Nyquist verdict with the exact deadtime (analysis/loop_analysis.h), the
// plant's ultimate gain, and the sampled-data step response (design/closed_loop.h).
#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "atomic_file.h"
#include "commands.h"
#include "exit_codes.h"
#include "files/gains_file.h"
#include "identune/analysis/error.h"
#include "identune/analysis/loop_analysis.h"
#include "identune/design/closed_loop.h"
#include "identune/ident/csv_reader.h"
#include "json_util.h"
#include "files/model_file.h"
#include "reference_profile.h"
#include "steps.h"
#include "text_format.h"

namespace identune::cli {
namespace {

using nlohmann::json;

json LoopJson(const analysis::LoopAnalysis& a) {
  const auto& m = a.margins;
  json gain = json::array(), phase = json::array();
  for (const auto& c : m.gain_crossings) {
    gain.push_back({{"frequency_rad_per_s", c.frequency_rad_per_s},
                    {"phase_margin_deg", c.phase_margin_deg},
                    {"delay_margin_s", c.delay_margin_s}});
  }
  for (const auto& c : m.phase_crossings) {
    phase.push_back(
        {{"frequency_rad_per_s", c.frequency_rad_per_s}, {"gain_margin", c.gain_margin}});
  }
  return {{"stable", a.nyquist.stable},
          {"encirclements", a.nyquist.encirclements},
          {"open_loop_rhp_poles", a.nyquist.open_loop_rhp_poles},
          {"closed_loop_rhp_poles",
           a.nyquist.neutral ? json(nullptr) : json(a.nyquist.closed_loop_rhp_poles)},
          {"neutral", a.nyquist.neutral},
          {"Ms", FiniteOrNull(a.peaks.Ms)},
          {"Ms_frequency_rad_per_s", FiniteOrNull(a.peaks.Ms_frequency_rad_per_s)},
          {"Mt", FiniteOrNull(a.peaks.Mt)},
          {"Mt_frequency_rad_per_s", FiniteOrNull(a.peaks.Mt_frequency_rad_per_s)},
          {"largest_listed_gain_margin", analysis::kLargestListedGainMargin},
          {"noise_to_control_peak", FiniteOrNull(a.peaks.noise_to_control_peak)},
          {"gain_margin", FiniteOrNull(m.gain_margin)},
          {"gain_margin_db", FiniteOrNull(m.gain_margin_db)},
          {"phase_crossover_rad_per_s", FiniteOrNull(m.phase_crossover_rad_per_s)},
          {"phase_margin_deg", FiniteOrNull(m.phase_margin_deg)},
          {"gain_crossover_rad_per_s", FiniteOrNull(m.gain_crossover_rad_per_s)},
          {"delay_margin_s", FiniteOrNull(m.delay_margin_s)},
          {"crossings", {{"gain", gain}, {"phase", phase}}}};
}

// A response that overflows (an unstable loop, an unstable plant fed open loop) has no
// step characteristics; it is reported as diverging rather than with infinite numbers.
bool Diverges(const design::ClosedLoopResponse& r) {
  if (!std::isfinite(r.ise) || !std::isfinite(r.iae)) return true;
  for (const double v : r.y) {
    if (!std::isfinite(v)) return true;
  }
  return false;
}

json StepJson(const design::ClosedLoopResponse& r) {
  if (Diverges(r)) return {{"diverges", true}, {"ise", nullptr}, {"iae", nullptr}};
  json step = {{"ise", r.ise},
               {"iae", r.iae},
               {"series", {{"time_s", r.time}, {"r", r.r}, {"y", r.y}, {"u", r.u}, {"e", r.e}}}};
  if (r.step) {
    step["overshoot_percent"] = r.step->overshoot_percent;
    step["rise_time_s"] = FiniteOrNull(r.step->rise_time_s);
    step["settling_time_s"] = FiniteOrNull(r.step->settling_time_s);
  }
  return step;
}

json CurvesJson(const analysis::LoopCurves& c) {
  return {{"frequency_rad_per_s", c.frequency_rad_per_s},
          {"nyquist_real", c.nyquist_real},
          {"nyquist_imag", c.nyquist_imag},
          {"loop_magnitude_db", c.loop_magnitude_db},
          {"loop_phase_deg", c.loop_phase_deg},
          {"sensitivity_db", c.sensitivity_db},
          {"complementary_sensitivity_db", c.complementary_sensitivity_db}};
}

std::string Or(const std::optional<double>& v, const char* unit = "") {
  return v ? FormatNumber(*v) + unit : std::string("none");
}

}  // namespace

AnalyzeStep Analyze(const AnalyzeOptions& options) {
  AnalyzeStep result;
  const analysis::TransferFunction plant = ReadModelFile(options.model, options.order);
  std::optional<design::PidGains> gains;
  if (!options.pid.empty()) gains = ReadGainsFile(options.pid);
  const analysis::TransferFunction loop =
      gains ? analysis::Series(gains->Feedback(), plant) : plant;
  const analysis::LoopAnalysis a =
      gains ? analysis::AnalyzeLoop(loop, gains->Feedback()) : analysis::AnalyzeLoop(loop);
  const analysis::UltimateGain u = analysis::ComputeUltimateGain(plant);

  const analysis::LoopCurves curves = analysis::ComputeLoopCurves(loop);
  json root = {{"plant",
                {{"Ku", FiniteOrNull(u.Ku)},
                 {"Tu_s", FiniteOrNull(u.Tu_s)},
                 {"w180_rad_per_s", FiniteOrNull(u.w180_rad_per_s)}}},
               {"loop", LoopJson(a)},
               {"sampled_loop", nullptr}};
  std::optional<analysis::LoopAnalysis> sampled;
  if (options.sampled && gains) {
    const analysis::SampledPlant sampled_plant(plant, options.Ts);
    sampled = analysis::AnalyzeSampledLoop(
        sampled_plant, design::DiscreteFeedback(design::Discretise(*gains, options.Ts)));
    root["sampled_loop"] = LoopJson(*sampled);
    root["sampled_curves"] = CurvesJson(analysis::ComputeSampledLoopCurves(
        sampled_plant, design::DiscreteFeedback(design::Discretise(*gains, options.Ts))));
  }
  root["curves"] = CurvesJson(curves);
  design::ClosedLoopOptions loop_options;
  loop_options.Ts = options.Ts;
  loop_options.horizon_s = options.horizon_s;
  loop_options.noise_sd = options.noise_sd;
  loop_options.seed = options.seed;
  loop_options.load_disturbance = options.load_disturbance;
  loop_options.load_disturbance_time_s = options.load_disturbance_time_s;
  if (!options.reference.empty()) {
    loop_options.reference = ReadReferenceProfile(options.reference, options.Ts);
    loop_options.horizon_s = static_cast<double>(loop_options.reference.size()) * options.Ts;
  }
  std::optional<design::ClosedLoopResponse> closed;
  if (gains) closed = design::SimulateClosedLoop(plant, *gains, loop_options);
  std::optional<design::ClosedLoopResponse> open;
  if (plant.StaticGain() && *plant.StaticGain() != 0.0) {
    open = design::SimulateWithoutController(plant, loop_options);
  }
  json step = closed ? StepJson(*closed) : json::object();
  step["without_controller"] = open ? StepJson(*open) : json(nullptr);
  root["step"] = step;
  result.analysis_json = FormatJson(root, 1) + "\n";
  std::string& table = result.table;
  fmt::format_to(std::back_inserter(table), "plant: G(s) = {}\n", FormatTransferFunction(plant));
  fmt::format_to(std::back_inserter(table), "  ultimate gain Ku {}, w180 {} rad/s, Tu {}\n",
                 Or(u.Ku), Or(u.w180_rad_per_s), Or(u.Tu_s, " s"));
  if (gains) {
    fmt::format_to(std::back_inserter(table), "controller: Kp {} Ti {} s Td {} s b {} N {}\n",
                   FormatNumber(gains->Kp()), FormatNumber(gains->Ti()), FormatNumber(gains->Td()),
                   FormatNumber(gains->b()), FormatNumber(gains->N()));
  }
  fmt::format_to(std::back_inserter(table), "loop ({}), deadtime exact:\n",
                 gains ? "C G" : "G alone");
  if (a.nyquist.neutral) {
    fmt::format_to(std::back_inserter(table),
                   "  Nyquist: UNSTABLE: a neutral delay system (biproper loop with deadtime and "
                   "|L(inf)| >= 1): infinitely many closed-loop poles at or right of the "
                   "imaginary axis, which no margin removes; lower the high-frequency gain (a "
                   "derivative filter, a smaller Kp)\n");
  } else {
    fmt::format_to(std::back_inserter(table),
                   "  Nyquist: {} ({} clockwise encirclements of -1, {} open-loop RHP poles, {} "
                   "closed-loop RHP poles)\n",
                   a.nyquist.stable ? "stable" : "UNSTABLE", a.nyquist.encirclements,
                   a.nyquist.open_loop_rhp_poles, a.nyquist.closed_loop_rhp_poles);
  }
  const auto at = [](double w) {
    return std::isfinite(w) ? FormatNumber(w) + " rad/s" : std::string("w -> inf");
  };
  fmt::format_to(std::back_inserter(table), "  Ms {} at {}, Mt {} at {}{}\n",
                 FormatNumber(a.peaks.Ms), at(a.peaks.Ms_frequency_rad_per_s),
                 FormatNumber(a.peaks.Mt), at(a.peaks.Mt_frequency_rad_per_s),
                 a.peaks.noise_to_control_peak
                     ? ", noise-to-control peak " + FormatNumber(*a.peaks.noise_to_control_peak)
                     : "");
  fmt::format_to(
      std::back_inserter(table),
      "  gain margin {} ({} dB) at {} rad/s; phase margin {} deg at {} rad/s; delay margin {}\n",
      Or(a.margins.gain_margin), Or(a.margins.gain_margin_db),
      Or(a.margins.phase_crossover_rad_per_s), Or(a.margins.phase_margin_deg),
      Or(a.margins.gain_crossover_rad_per_s), Or(a.margins.delay_margin_s, " s"));
  if (sampled) {
    fmt::format_to(
        std::back_inserter(table),
        "sampled loop (Ts {} s, ZOH plant with fractional delay, controller without limits):\n",
        FormatNumber(options.Ts));
    fmt::format_to(
        std::back_inserter(table),
        "  Nyquist: {}; Ms {} at {} rad/s; gain margin {}; phase margin {} deg; delay margin {}\n",
        sampled->nyquist.stable ? "stable" : "UNSTABLE", FormatNumber(sampled->peaks.Ms),
        FormatNumber(sampled->peaks.Ms_frequency_rad_per_s), Or(sampled->margins.gain_margin),
        Or(sampled->margins.phase_margin_deg), Or(sampled->margins.delay_margin_s, " s"));
  }
  auto print_step = [&](const char* name, const design::ClosedLoopResponse& r) {
    if (Diverges(r)) {
      fmt::format_to(std::back_inserter(table),
                     "  {}: diverges (unstable): no step characteristics\n", name);
      return;
    }
    fmt::format_to(std::back_inserter(table), "  {}: ISE {}, IAE {}", name, FormatNumber(r.ise),
                   FormatNumber(r.iae));
    if (r.step) {
      fmt::format_to(std::back_inserter(table), ", overshoot {} %, rise {}, settling {}",
                     FormatNumber(r.step->overshoot_percent), Or(r.step->rise_time_s, " s"),
                     Or(r.step->settling_time_s, " s"));
    }
    fmt::format_to(std::back_inserter(table), "\n");
  };
  fmt::format_to(std::back_inserter(table), "{}, Ts {} s, {} s:\n",
                 options.reference.empty() ? std::string("unit step")
                                           : "reference profile " + options.reference,
                 FormatNumber(options.Ts), FormatNumber(loop_options.horizon_s));
  if (closed) print_step("with controller", *closed);
  if (open) print_step("without controller (r/K fed in)", *open);
  return result;
}

namespace {

int RunAnalyze(const AnalyzeOptions& options) {
  RefuseToReplace(options.out, options.force);
  const AnalyzeStep step = Analyze(options);
  if (!options.out.empty()) WriteFileAtomically(options.out, step.analysis_json);
  if (options.json) {
    fmt::print("{}", step.analysis_json);
    return kSuccess;
  }
  fmt::print("{}", step.table);
  if (!options.out.empty()) fmt::print("wrote {}\n", options.out);
  return kSuccess;
}

}  // namespace

void AddAnalyzeCommand(CLI::App& app, Action& action) {
  auto options = std::make_shared<AnalyzeOptions>();
  CLI::App* command = app.add_subcommand(
      "analyze",
      "Nyquist stability, Ms/Mt, gain/phase/delay margins and the step response, deadtime exact");
  command->add_option("--model", options->model, "Plant: model file or models.json")->required();
  command->add_option("--order", options->order, "With a models.json: the order to use")
      ->check(CLI::Range(1, 3));
  command->add_option("--pid", options->pid,
                      "Gains file {\"Kp\", \"Ti\", \"Td\", \"b\", \"N\"}; omit: L = G");
  command->add_option("--Ts", options->Ts, "Sample time [s] of the simulated loop")
      ->check(kPositive)
      ->capture_default_str();
  command->add_option("--horizon-s", options->horizon_s, "Simulated time [s]")
      ->check(kPositive)
      ->capture_default_str();
  command->add_option(
      "--reference", options->reference,
      "Reference profile CSV (time,r) at --Ts; default a unit step over --horizon-s");
  command
      ->add_option("--noise-sd", options->noise_sd, "Measurement noise on y in the simulated loop")
      ->check(kNonNegative);
  command->add_option("--seed", options->seed, "Seed of the measurement noise");
  command->add_option("--load-disturbance", options->load_disturbance,
                      "Step added to the plant input in the simulated loop [input unit]");
  command
      ->add_option("--load-disturbance-time-s", options->load_disturbance_time_s,
                   "When the load disturbance starts [s]")
      ->check(kNonNegative);
  AddOutputOptions(*command, options->out, options->force, "Write analysis.json here");
  command->add_flag("--json", options->json, "Print the JSON instead of the table");
  command->callback([&action, options, command] {
    options->sampled = command->count("--Ts") > 0;
    action = [options] { return RunAnalyze(*options); };
  });
}

}  // namespace identune::cli
