#include "identune/design/mechanism_drive.h"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "identune/analysis/error.h"

namespace identune::design {

std::vector<double> ScrewSpeedHistory(const MechanismDimensions& m,
                                      std::span<const double> motor_speed_rad_per_s,
                                      double gear_ratio, double Ts) {
  ThrowIfInvalid(m);
  if (!std::isfinite(gear_ratio) || gear_ratio <= 0.0) {
    throw InvalidInput(fmt::format("gear ratio {} is not positive", gear_ratio));
  }
  if (!std::isfinite(Ts) || Ts <= 0.0) {
    throw InvalidInput(fmt::format("Ts {} s is not positive", Ts));
  }
  constexpr double kTurn = 2.0 * std::numbers::pi;
  std::vector<double> screw(motor_speed_rad_per_s.size());
  double q = 0.0;
  for (std::size_t k = 0; k < motor_speed_rad_per_s.size(); ++k) {
    const double w = motor_speed_rad_per_s[k];
    if (!std::isfinite(w)) {
      throw InvalidInput(fmt::format("motor speed at sample {} is not a finite number", k));
    }
    if (k > 0) q += 0.5 * (motor_speed_rad_per_s[k - 1] + w) / gear_ratio * Ts;
    const double angle = std::fmod(std::fmod(q, kTurn) + kTurn, kTurn);
    const auto state = EvaluateMechanism(m, angle, 1.0);
    if (!state) {
      throw InvalidInput(fmt::format(
          "the linkage cannot be assembled at the input angle {} rad that sample {} reaches", angle,
          k));
    }
    screw[k] = state->dphi_dq * w / gear_ratio;
  }
  return screw;
}

}  // namespace identune::design
