// The ball-screw mechanism (mechanism.h) driven by a motor whose speed is sampled: the
// screw speed that a motor-speed history gives, for the paper's Fig. 16 comparison (the
// screw under the tuned speed loop against the ideal constant-speed drive).
//
//   const std::vector<double> screw = ScrewSpeedHistory(table1, motor_speed, 10.0, 0.001);
//
// The input link turns at motor speed / gear ratio; its angle is the trapezoidal integral
// of that speed from q = 0 (exact for a constant or linearly changing speed), taken modulo
// 2 pi, and the screw turns at dphi/dq(q) times the input speed:
//   q[0] = 0,  q[k] = q[k-1] + Ts (w[k-1] + w[k]) / (2 gear_ratio),
//   screw[k] = dphi/dq(q[k]) w[k] / gear_ratio.
#pragma once

#include <span>
#include <vector>

#include "identune/design/mechanism.h"

namespace identune::design {

/// @param motor_speed_rad_per_s  w[k], the motor speed at t = k Ts [rad/s], finite
/// @param gear_ratio  motor turns per input turn, finite and > 0
/// @param Ts  sample time [s], finite and > 0
/// @return the screw speed [rad/s] at each sample
/// @throws identune::InvalidInput for invalid dimensions or arguments, or when the linkage
///         cannot be assembled at an angle the input reaches (naming the sample and angle).
std::vector<double> ScrewSpeedHistory(const MechanismDimensions& m,
                                      std::span<const double> motor_speed_rad_per_s,
                                      double gear_ratio, double Ts);

}  // namespace identune::design
