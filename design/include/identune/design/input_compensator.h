// The dead-zone compensator: the inverse of a plant's input characteristic
// (analysis/input_map.h, v = dz(u - u0)) placed between the controller and the actuator, so
// that the controller's output c reaches the linear part as v = c. It is the single
// definition that the sampled closed loop (closed_loop.h), the tuner's cost
// (tracking_cost.h) and the exported firmware (firmware_header.h) run.
//
//   const InputCompensator k = CompensatorFor(plant.input);   // w = 0.1 (upper - lower)
//   double u = Compensate(k, c);                              // then clamped to [umin, umax]
//
// With u0 the input offset, [lower, upper] the dead zone and w the half-width of a linear
// band around c = 0:
//
//   u = u0 + c + upper                                         for c >  w
//   u = u0 + c + lower                                         for c < -w
//   u = u0 + c (1 + (upper - lower) / (2 w)) + (upper + lower) / 2   for |c| <= w
//
// evaluated left to right as written (the firmware header's lines are the same). Outside
// the band the inverse is exact: dz(u - u0) = c. The band is the straight line joining the
// two branches (continuous at c = +-w); without it u would jump by the whole dead-zone width
// each time c changes sign, and measurement noise would make the drive chatter between
// u0 + lower and u0 + upper. The price of the band: for |c| below about
// w (upper - lower) / (upper - lower + 2 w) the applied u is still inside the dead zone (a
// residual dead zone, a twelfth of the original for the default w), and in the band the
// noise in c reaches u amplified by 1 + (upper - lower) / (2 w) (6 for the default) rather
// than as a full-width switch. The default w = 0.1 (upper - lower) is that compromise.
//
// A zero-width dead zone (lower == upper, e.g. an offset only) has w = 0: u = u0 + c + upper
// everywhere, exact.
//
// Where it sits: the actuator limits [umin, umax] of PidGains are the physical limits on
// the applied voltage u, so they clamp u after the compensator, and the anti-windup tracks
// the difference between the clamped and the unclamped applied u (pid_step.h):
//   c = P + I + D;  w_u = Compensate(c);  u = clamp(w_u, umin, umax);
//   I = I + bi (r - y) + ao (u - w_u)
// Without a compensator w_u = c and this is the refined PID of refined_pid.h unchanged.
#pragma once

#include <string>

#include "identune/analysis/input_map.h"

namespace identune::design {

/// The compensator's coefficients (the exported header's u0, lower, upper, w).
struct InputCompensator {
  double u0 = 0.0;     ///< input offset [input unit]
  double lower = 0.0;  ///< dead zone's lower threshold [input unit], <= upper
  double upper = 0.0;  ///< dead zone's upper threshold [input unit]
  double w = 0.0;      ///< band half-width [controller output unit], > 0 unless lower == upper

  /// Every coefficient finite, lower <= upper, w >= 0 and w > 0 when lower < upper (else u
  /// would jump by the dead-zone width at c = 0).
  bool IsValid(std::string* why) const;
};

/// w / (upper - lower) of CompensatorFor's default, see the header comment.
inline constexpr double kDefaultCompensatorBand = 0.1;

/// What the tuner, the CLI and the firmware say when a model has an input characteristic:
/// Ms, the margins and the Nyquist verdict are computed on the linear part G(s) e^(-theta s)
/// alone, the compensator taken as the exact inverse.
inline constexpr const char* kLinearPartNote =
    "Ms and margins are of the linear part, the dead-zone compensation taken as exact";

/// The compensator of `map`: u0 = offset, lower/upper its dead zone's (0, 0 without one),
/// w = band_fraction (upper - lower).
/// @throws identune::InvalidInput when the map is invalid (InputMap::IsValid) or
///         band_fraction is not finite and > 0.
InputCompensator CompensatorFor(const analysis::InputMap& map,
                                double band_fraction = kDefaultCompensatorBand);

/// Refuses actuator limits that the dead zone covers: when umax <= u0 + upper and
/// umin >= u0 + lower, no applied u leaves the zone and no command moves the plant.
/// (One side out of reach is allowed: a drive that cannot reverse.) Infinite limits are
/// absent. @throws identune::InvalidInput naming the zone and the range.
void RequireLimitsBeyondDeadZone(const InputCompensator& k, double umin, double umax);

/// The applied input u for controller output c (the formula above, as written).
inline double Compensate(const InputCompensator& k, double c) {
  if (c > k.w) return k.u0 + c + k.upper;
  if (c < -k.w) return k.u0 + c + k.lower;
  if (!(k.w > 0.0)) return k.u0 + c + k.upper;  // w = 0: c is +-0 and lower == upper
  return k.u0 + c * (1.0 + (k.upper - k.lower) / (2.0 * k.w)) + (k.upper + k.lower) / 2.0;
}

}  // namespace identune::design
