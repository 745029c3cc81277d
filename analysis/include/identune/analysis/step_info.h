// Characteristics of a sampled step response, as MATLAB's stepinfo reports them: rise
// time (10 % to 90 % of the final value), settling time (into and staying within a band
// of 2 % of the final value), overshoot and peak.
//
//   const auto y = StepResponse(g, 0.001, 2000);
//   const StepInfo info = ComputeStepInfo(y, 0.001, *g.StaticGain());
//
// Crossing times are interpolated linearly between samples. An absent quantity is
// std::nullopt: no rise time when the response never reaches 90 % within the record, no
// settling time when its last sample is still outside the band.
#pragma once

#include <optional>
#include <span>

namespace identune::analysis {

struct StepInfo {
  double final_value = 0.0;               ///< the value settled to (as given)
  std::optional<double> rise_time_s;      ///< 10 % -> 90 % of final_value
  std::optional<double> settling_time_s;  ///< last entry into the +-2 % band
  double overshoot_percent = 0.0;         ///< 100 (peak - final)/|final|, >= 0
  double peak = 0.0;                      ///< the sample furthest towards final_value
  double peak_time_s = 0.0;
};

/// @param y            samples y(k Ts) of a step response starting at t = 0 from rest
/// @param Ts           sample time [s] > 0
/// @param final_value  the steady-state value (e.g. static gain times step amplitude), != 0
/// @param settling_band fraction of |final_value| for the settling band (default 2 %)
/// @throws identune::InvalidInput if y is empty, Ts <= 0, final_value is 0 or not finite.
StepInfo ComputeStepInfo(std::span<const double> y, double Ts, double final_value,
                         double settling_band = 0.02);

}  // namespace identune::analysis
