// The analysis step of the workflow (`identune analyze` and identune.analyze): the loop's
// robustness (continuous and sampled), its curves, the ultimate gain and the simulated
// closed and open loops. analysis_file.h turns an AnalyzeStep into analysis.json.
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

struct AnalyzeStep {
  analysis::TransferFunction plant;
  std::optional<design::PidGains> gains;  ///< absent: L = G
  analysis::LoopAnalysis loop;
  analysis::LoopCurves curves;
  analysis::UltimateGain ultimate;
  std::optional<analysis::LoopAnalysis> sampled;
  std::optional<analysis::LoopCurves> sampled_curves;
  std::optional<design::ClosedLoopResponse> closed;  ///< with a controller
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
