// The continuous-time step response of a two-degree-of-freedom loop with an exact
// deadtime: the analogue loop the sampled controller approximates, and the reference the
// sampled-data simulation (design/closed_loop.h) converges to as Ts -> 0.
//
//   u(t) = F(s) r - C(s) y,    y(t) = G(s) u(t - theta),    r(t) = 1 for t >= 0
//
// from rest (every state and every past input zero). Unit feedback is F = C; for the
// refined PID, C and F are PidGains::Feedback() and SetPoint().
//
//   const ContinuousStepResponse s = SimulateContinuousStep(g, c, c, 1e-3, 2.0);
//
// Method. The loop is a delay-differential equation in the stacked state of C, F and G
// (state_space.h). It is integrated by the method of steps with classical fourth-order
// Runge-Kutta on a fixed step h that divides theta exactly (h = theta / ceil(theta /
// max_step)), so every breakpoint of the solution (t = k theta) is a grid point and the
// delayed input of step n is the input of step n - theta/h, stored at its start, midpoint
// and end. The midpoint value comes from the cubic Hermite interpolant of the state, and
// the start and end values are kept separately, so inputs that jump (a set-point weight
// on a step) are taken from the correct side. The global error is O(h^4), and a solution
// that is piecewise polynomial of degree <= 3 is reproduced to rounding error: the loop
// e^(-s) 2/s in unit feedback gives exactly y = 2(t-1) on [1, 2] and
// 2(t-1) - 2(t-2)^2 on [2, 3].
#pragma once

#include <vector>

#include "identune/analysis/transfer_function.h"

namespace identune::analysis {

struct ContinuousStepResponse {
  double step_s = 0.0;  ///< the step h actually used (<= max_step_s)
  /// At t_k = k h, k = 0..ceil(horizon/h): the plant output y and the controller output u
  /// (values just after t_k, so u[0] includes the set-point path's jump).
  std::vector<double> time, y, u;
};

/// @param plant      G(s) e^(-theta s), proper
/// @param feedback   C(s), proper, no deadtime
/// @param setpoint   F(s), proper, no deadtime
/// @param max_step_s largest integration step [s], finite and > 0
/// @param horizon_s  simulated time [s], finite and >= max_step_s
/// @throws identune::InvalidInput for a controller with deadtime, invalid steps, more
///         than 10^7 steps, or an ill-posed loop (no deadtime and 1 + D_C D_G = 0).
ContinuousStepResponse SimulateContinuousStep(const TransferFunction& plant,
                                              const TransferFunction& feedback,
                                              const TransferFunction& setpoint, double max_step_s,
                                              double horizon_s);

}  // namespace identune::analysis
