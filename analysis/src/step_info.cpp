#include "identune/analysis/step_info.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "identune/analysis/error.h"

namespace identune::analysis {
namespace {

// First time the response, normalised by the final value, reaches `level`; linear
// interpolation between the two samples around the crossing.
std::optional<double> FirstCrossing(std::span<const double> y, double Ts, double final_value,
                                    double level) {
  double previous = 0.0;  // the response starts from rest
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double value = y[k] / final_value;
    if (value >= level) {
      if (k == 0) return 0.0;
      const double fraction = (level - previous) / (value - previous);
      return (static_cast<double>(k) - 1.0 + fraction) * Ts;
    }
    previous = value;
  }
  return std::nullopt;
}

}  // namespace

StepInfo ComputeStepInfo(std::span<const double> y, double Ts, double final_value,
                         double settling_band) {
  if (y.empty()) throw InvalidInput("step response has no samples");
  if (!std::isfinite(Ts) || Ts <= 0.0) {
    throw InvalidInput(fmt::format("Ts {} s is not positive", Ts));
  }
  if (!std::isfinite(final_value) || final_value == 0.0) {
    throw InvalidInput(fmt::format("final value {} is not a finite non-zero number", final_value));
  }
  if (!(settling_band > 0.0 && settling_band < 1.0)) {
    throw InvalidInput(fmt::format("settling band {} is not in (0, 1)", settling_band));
  }
  StepInfo info;
  info.final_value = final_value;
  const auto t10 = FirstCrossing(y, Ts, final_value, 0.1);
  const auto t90 = FirstCrossing(y, Ts, final_value, 0.9);
  if (t10 && t90) info.rise_time_s = *t90 - *t10;

  std::size_t peak_index = 0;
  for (std::size_t k = 1; k < y.size(); ++k) {
    if (y[k] / final_value > y[peak_index] / final_value) peak_index = k;
  }
  info.peak = y[peak_index];
  info.peak_time_s = static_cast<double>(peak_index) * Ts;
  info.overshoot_percent = std::max(0.0, 100.0 * (info.peak - final_value) / final_value);

  const double band = settling_band * std::abs(final_value);
  const auto outside = [&](std::size_t k) { return std::abs(y[k] - final_value) > band; };
  if (!outside(y.size() - 1)) {
    std::size_t k = y.size() - 1;
    while (k > 0 && !outside(k - 1)) --k;
    if (k == 0) {
      info.settling_time_s = 0.0;
    } else {
      // Interpolate where |y - final| crosses the band between samples k-1 and k.
      const double e0 = std::abs(y[k - 1] - final_value);
      const double e1 = std::abs(y[k] - final_value);
      const double fraction = e0 == e1 ? 1.0 : (e0 - band) / (e0 - e1);
      info.settling_time_s = (static_cast<double>(k) - 1.0 + fraction) * Ts;
    }
  }
  return info;
}

}  // namespace identune::analysis
