// The sampled-data loop a drive runs: at t_k = k Ts the controller reads y[k] and applies
// u[k] through a zero-order hold to the plant (exact ZOH with fractional deadtime,
// analysis/discretization.h), starting from rest. This is the loop the tuner scores
// (the paper's Eq. 14) and the one the firmware header implements.
//
//   ClosedLoopOptions options;                       // Ts 1 ms, 2 s, unit step
//   const ClosedLoopResponse response = SimulateClosedLoop(g, gains, options);
//   double ise = response.ise;                       // Ts sum (r - y)^2
//
// ISE = Ts sum_{k=0}^{n-1} (r[k] - y[k])^2 and IAE = Ts sum |r[k] - y[k]| (left rectangle
// over the horizon, n = round(horizon/Ts)). SimulateWithoutController feeds r/K straight
// to the plant (K its static gain), the open-loop comparison of the paper's Fig. 16.
//
// A plant with an input characteristic (analysis/input_map.h, a dead zone and an offset)
// is driven by v = plant_input(u); a load disturbance adds to v (it is a load on the linear
// part, behind the dead zone). With a compensator the controller's output c passes through
// its inverse before the actuator limits (input_compensator.h, the formula and where the
// clamp sits):
//   c = P + I + D,  u = clamp(Compensate(c), umin, umax),  v = dz(u - u0)
// and outside the compensator's band v = c: the loop is the linear loop. With the identity
// map and no compensator (the defaults) everything is bit-identical to the linear loop.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "identune/analysis/input_map.h"
#include "identune/analysis/step_info.h"
#include "identune/analysis/transfer_function.h"
#include "identune/design/input_compensator.h"
#include "identune/design/refined_pid.h"

namespace identune::design {

struct ClosedLoopOptions {
  double Ts = 0.001;       ///< sample time [s], > 0
  double horizon_s = 2.0;  ///< simulated time [s], >= 10 Ts
  /// r[k] for k = 0..n-1; empty: a unit step. Must have n samples when given.
  std::vector<double> reference;
  double noise_sd = 0.0;                 ///< white noise on the measured y [output unit]
  std::uint64_t seed = 1;                ///< of the noise
  double load_disturbance = 0.0;         ///< step added to the plant input [input unit]
  double load_disturbance_time_s = 0.0;  ///< when it starts [s]
  /// The plant's input characteristic v = dz(u - u0); the identity by default.
  analysis::InputMap plant_input;
  /// Applied between the controller's output c and the limits (input_compensator.h);
  /// none: u = clamp(c). Usually CompensatorFor(plant_input).
  std::optional<InputCompensator> compensator;

  bool IsValid(std::string* why) const;
  /// n = round(horizon_s / Ts).
  std::size_t samples() const;
};

struct ClosedLoopResponse {
  /// n samples each: y the plant output (the controller reads y plus noise), u the input
  /// the actuator applies (after compensator and limits), c the controller's output before
  /// them (c == u without compensator and limits), e = r - y.
  std::vector<double> time, r, y, u, c, e;
  double ise = 0.0;
  double iae = 0.0;
  /// Step characteristics when the reference is a step (constant), else absent.
  std::optional<analysis::StepInfo> step;
};

/// A biproper plant without deadtime passes u[k] straight to y[k] = y_free + D u[k]; with
/// the controller's u[k] = v_free - (Kp + bd) y[k] the sample's equation is solved in
/// closed form (clamped to the limits), and the controller then reads that y[k].
/// The solve is not made through a nonlinearity: such a plant with a plant_input that is
/// not the identity, or with a compensator, is refused.
/// @throws identune::InvalidInput for invalid options, or for such a plant when
///         1 + (Kp + bd) D is 0 (no unique solution), or not positive with output limits
///         (several clamped solutions), or with an input characteristic or compensator.
ClosedLoopResponse SimulateClosedLoop(const analysis::TransferFunction& plant,
                                      const PidGains& gains, const ClosedLoopOptions& options);

/// c = r / K without feedback (through the compensator when there is one). @throws identune::InvalidInput also for a plant without a
///         finite non-zero static gain.
ClosedLoopResponse SimulateWithoutController(const analysis::TransferFunction& plant,
                                             const ClosedLoopOptions& options);

}  // namespace identune::design
