// identune analyze: is the loop stable, how robust is it, how does it track and reject a
// load? Margins, Ms, Mt, Mks and the Nyquist verdict with the exact deadtime
// (analysis/loop_analysis.h), the plant's ultimate gain, and the sampled-data set-point and
// load responses (design/closed_loop.h, design/tuning_objective.h); with --sampled also the
// sampled loop at --Ts.
#include "identune/workflow/analyze.h"

#include <fmt/format.h>

#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "identune/analysis/loop_analysis.h"
#include "identune/design/closed_loop.h"
#include "identune/design/input_compensator.h"
#include "identune/design/tuning_objective.h"
#include "identune/workflow/analysis_file.h"
#include "identune/workflow/export.h"
#include "identune/workflow/fit.h"
#include "identune/workflow/gains_file.h"
#include "identune/workflow/model_file.h"
#include "identune/workflow/reference_profile.h"
#include "identune/workflow/setting_rules.h"
#include "identune/workflow/text_format.h"
#include "identune/workflow/tune.h"

namespace identune::workflow {

void CheckAnalyzeOptions(const AnalyzeOptions& o) {
  Require("Ts", o.Ts);
  Require("horizon_s", o.horizon_s);
  Require("noise_sd", o.noise_sd);
  Require("load_disturbance", o.load_disturbance);
  Require("load_disturbance_time_s", o.load_disturbance_time_s);
}

bool Diverges(const design::ClosedLoopResponse& r) {
  if (!std::isfinite(r.ise) || !std::isfinite(r.iae)) return true;
  for (const double v : r.y) {
    if (!std::isfinite(v)) return true;
  }
  return false;
}

LoadResponse SimulateLoadResponse(const analysis::TransferFunction& plant,
                                  const design::PidGains& gains,
                                  const design::ClosedLoopOptions& loop) {
  LoadResponse load{design::SimulateClosedLoop(plant, gains, design::LoadLoop(loop))};
  const design::ClosedLoopResponse& r = load.response;
  for (std::size_t k = 0; k < r.e.size(); ++k) {
    load.ie += loop.Ts * r.e[k];
    if (std::abs(r.y[k]) > load.peak_abs_y) {
      load.peak_abs_y = std::abs(r.y[k]);
      load.peak_time_s = r.time[k];
    }
  }
  return load;
}

AnalyzeStep Analyze(const analysis::TransferFunction& plant,
                    const std::optional<design::PidGains>& gains, const AnalyzeOptions& options,
                    const analysis::InputMap& input,
                    const std::optional<design::InputCompensator>& compensator) {
  const analysis::TransferFunction loop =
      gains ? analysis::Series(gains->Feedback(), plant) : plant;
  AnalyzeStep s{
      plant,
      gains,
      gains ? analysis::AnalyzeLoop(loop, gains->Feedback()) : analysis::AnalyzeLoop(loop),
      analysis::ComputeLoopCurves(loop),
      analysis::ComputeUltimateGain(plant),
      std::nullopt,
      std::nullopt,
      std::nullopt,
      std::nullopt,
      std::nullopt,
      options.Ts,
      options.horizon_s,
      options.reference,
      input,
      compensator};
  // The margins, Ms and Nyquist above are of the linear part; the simulated loops run
  // through the plant's dead zone and offset with the compensator, as the tuner's did.
  if (!s.compensator && !input.IsIdentity()) s.compensator = design::CompensatorFor(input);
  if (options.sampled && gains) {
    const analysis::SampledPlant sampled_plant(plant, options.Ts);
    s.sampled = analysis::AnalyzeSampledLoop(
        sampled_plant, design::DiscreteFeedback(design::Discretize(*gains, options.Ts)));
    s.sampled_curves = analysis::ComputeSampledLoopCurves(
        sampled_plant, design::DiscreteFeedback(design::Discretize(*gains, options.Ts)));
  }
  design::ClosedLoopOptions loop_options;
  loop_options.Ts = options.Ts;
  loop_options.horizon_s = options.horizon_s;
  loop_options.noise_sd = options.noise_sd;
  loop_options.seed = options.seed;
  loop_options.load_disturbance = options.load_disturbance;
  loop_options.load_disturbance_time_s = options.load_disturbance_time_s;
  loop_options.plant_input = input;
  loop_options.compensator = s.compensator;
  if (!options.reference.empty()) {
    loop_options.reference = ReadReferenceProfile(options.reference, options.Ts);
    loop_options.horizon_s = static_cast<double>(loop_options.reference.size()) * options.Ts;
  }
  s.horizon_s = loop_options.horizon_s;
  if (gains) {
    s.closed = design::SimulateClosedLoop(plant, *gains, loop_options);
    s.load = SimulateLoadResponse(plant, *gains, loop_options);
  }
  if (plant.StaticGain() && *plant.StaticGain() != 0.0) {
    s.open = design::SimulateWithoutController(plant, loop_options);
  }
  return s;
}

}  // namespace identune::workflow
