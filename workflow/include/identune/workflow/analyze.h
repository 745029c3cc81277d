// The analysis step of the workflow (`identune analyze` and identune.analyze): the loop's
// robustness (continuous and sampled: Ms, Mt, Mks, margins, Nyquist), its curves, the
// ultimate gain and the simulated loops: the set-point response, the load-disturbance
// response (the loop of design::LoadLoop: reference 0, a unit step load at the plant input
// from t = 0, the loop the tuner's load objectives score) and the plant fed open loop.
// analysis_file.h turns an AnalyzeStep into analysis.json.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "identune/analysis/input_map.h"
#include "identune/analysis/loop_analysis.h"
#include "identune/design/closed_loop.h"
#include "identune/design/input_compensator.h"
#include "identune/design/refined_pid.h"

namespace identune::workflow {

struct AnalyzeOptions {
  double Ts = 0.001;
  double horizon_s = 2.0;
  std::string reference;  ///< empty: a unit step over horizon_s
  double noise_sd = 0.0;
  std::uint64_t seed = 1;
  double load_disturbance = 0.0;
  double load_disturbance_time_s = 0.0;
  bool sampled = false;  ///< also the sampled loop at Ts (with a controller)
};
/// Checks options set field by field (Python; the CLI checks each flag by the same rules as
/// it parses). @throws SettingError naming the field.
void CheckAnalyzeOptions(const AnalyzeOptions& options);

/// The response to a unit step load at the plant input from t = 0 with the reference at 0
/// (design::LoadLoop of the analysed loop, over the same horizon), e = -y.
struct LoadResponse {
  design::ClosedLoopResponse response;  ///< its ise and iae are design::EvaluateObjectives'
  /// IE = Ts sum e[k] (left rectangle, as ISE and IAE): it tends to -Ti/Kp as the horizon
  /// grows for a stable loop with integral action (the integral settles u at -1 against
  /// the load), i.e. -1/ki; EvaluateObjectives' load_ie is Ti/Kp, its size for Kp > 0.
  double ie = 0.0;
  double peak_abs_y = 0.0;   ///< max |y[k]|, the largest deviation per unit of load
  double peak_time_s = 0.0;  ///< the first time y reaches it [s]
};
/// @throws identune::InvalidInput as design::SimulateClosedLoop.
LoadResponse SimulateLoadResponse(const analysis::TransferFunction& plant,
                                  const design::PidGains& gains,
                                  const design::ClosedLoopOptions& loop);

struct AnalyzeStep {
  analysis::TransferFunction plant;
  std::optional<design::PidGains> gains;  ///< absent: L = G
  analysis::LoopAnalysis loop;
  analysis::LoopCurves curves;
  analysis::UltimateGain ultimate;
  std::optional<analysis::LoopAnalysis> sampled;
  std::optional<analysis::LoopCurves> sampled_curves;
  std::optional<design::ClosedLoopResponse> closed;  ///< with a controller
  std::optional<LoadResponse> load;                  ///< with a controller
  std::optional<design::ClosedLoopResponse> open;    ///< r/K fed in; absent when K = 0
  double Ts = 0.0;
  double horizon_s = 0.0;  ///< simulated: the reference profile's length when given
  std::string reference;   ///< empty: a unit step
  /// The plant's input characteristic; when it is not the identity the simulated loops run
  /// through it and `compensator`, and the analyses are of the linear part.
  analysis::InputMap input{};
  std::optional<design::InputCompensator> compensator{};
};
/// `input`: the plant's input characteristic (the model file's "input"); the closed loop
/// is simulated with it and `compensator` (the gains file's), or without one given, with
/// CompensatorFor(input) when the map is not the identity.
AnalyzeStep Analyze(const analysis::TransferFunction& plant,
                    const std::optional<design::PidGains>& gains, const AnalyzeOptions& options,
                    const analysis::InputMap& input = {},
                    const std::optional<design::InputCompensator>& compensator = std::nullopt);

/// A response that overflows (an unstable loop, an unstable plant fed open loop) has no
/// step characteristics; it is reported as diverging rather than with infinite numbers.
bool Diverges(const design::ClosedLoopResponse& r);

}  // namespace identune::workflow
