// The refined PID's one-sample algorithm (refined_pid.h), the single definition that
// RefinedPid::Step and the tuner's fast loop (tracking_cost.cpp) both inline. It must only
// be included by design sources, which are compiled with -ffp-contract=off, so that it
// rounds exactly as the exported C header does.
#pragma once

#include <cmath>

#include "identune/design/closed_loop.h"
#include "identune/design/refined_pid.h"

namespace identune::design::detail {

// y_prev is the previous measurement the controller read: y, or yf with a measurement
// filter, whose history goes one sample further back (y_prev2).
struct PidState {
  double I = 0.0, D = 0.0, y_prev = 0.0, y_prev2 = 0.0;
};

// What the controller reads of y: y itself, or the filtered yf (refined_pid.h), in the
// increment form yf_prev + f0 (y - yf_prev) + f2 (yf_prev2 - yf_prev), which a constant y
// passes exactly in any precision (the sum form's f1 = 1 - f0 - f2 would round off it).
inline double Measured(const PidCoefficients& c, const PidState& s, double y) {
  if (c.filter_order == 0) return y;
  return s.y_prev + c.f0 * (y - s.y_prev) + c.f2 * (s.y_prev2 - s.y_prev);
}

// The refined PID's sample with the applied-input map `compensate` between its output
// c = P + I + D and the clamp (input_compensator.h: the limits are on the applied u, and
// the anti-windup tracks u minus the unclamped applied value). With the identity
// (PidStep below) it is refined_pid.h's algorithm, operation for operation. `output`, when
// given, receives c.
template <typename Compensate>
inline double PidStep(const PidCoefficients& c, PidState& s, double r, double y_read,
                      const Compensate& compensate, double* output = nullptr) {
  const double y = Measured(c, s, y_read);
  const double P = c.Kp * (c.b * r - y);
  s.D = c.ad * s.D - c.bd * (y - s.y_prev);
  const double v = P + s.I + s.D;
  const double w = compensate(v);
  const double u = w < c.umin ? c.umin : (w > c.umax ? c.umax : w);
  s.I = s.I + c.bi * (r - y) + c.ao * (u - w);
  s.y_prev2 = s.y_prev;
  s.y_prev = y;
  if (output != nullptr) *output = v;
  return u;
}

struct NoCompensation {
  double operator()(double v) const { return v; }
};

inline double PidStep(const PidCoefficients& c, PidState& s, double r, double y) {
  return PidStep(c, s, r, y, NoCompensation{});
}

// A plant that passes u[k] straight to y[k] (biproper, no deadtime: y = y_free + D u) closes
// an algebraic equation with the controller, which reads y and answers at once. Before the
// clamp, one PidStep is u = v_free - g y with
//   v_free = Kp b r + I + ad D + bd y_prev   (its output for y = 0),  g = Kp + bd,
// so y = y_free + D u gives u = (v_free - g y_free) / (1 + g D). With a measurement filter
// the controller reads yf = f0 y + yf_free (Measured less f0 y): v_free also subtracts
// (Kp + bd) times the bracket and g = (Kp + bd) f0 (LoopGainOnY). Clamping that value is the
// exact solution of u = clamp(v_free - g (y_free + D u)) when 1 + g D > 0 (the right side
// then changes more slowly than u); when 1 + g D < 0 the clamped equation has several
// solutions, and when 1 + g D = 0 none or infinitely many: FeedthroughLoopIsWellPosed.
// g above: du/dy of one sample before the clamp.
inline double LoopGainOnY(const PidCoefficients& c) {
  return c.filter_order == 0 ? c.Kp + c.bd : (c.Kp + c.bd) * c.f0;
}

inline bool FeedthroughLoopIsWellPosed(const PidCoefficients& c, double D) {
  const double margin = 1.0 + LoopGainOnY(c) * D;
  const bool limited = c.umin > -HUGE_VAL || c.umax < HUGE_VAL;
  return limited ? margin > 0.0 : margin != 0.0;
}

// The input u[k] that solves the loop's sample equation for a controller reading
// y_read_free + D u[k] (the free output, plus the measurement noise where there is one).
// The caller forms y = y_free + D u and then runs PidStep on what the controller reads: its
// u equals this one to rounding, and its state is the algorithm's own.
inline double FeedthroughInput(const PidCoefficients& c, const PidState& s, double r,
                               double y_read_free, double D) {
  const double g = LoopGainOnY(c);
  double v_free = c.Kp * c.b * r + s.I + c.ad * s.D + c.bd * s.y_prev;
  if (c.filter_order != 0) {
    const double yf_free = s.y_prev - c.f0 * s.y_prev + c.f2 * (s.y_prev2 - s.y_prev);
    v_free = v_free - (c.Kp + c.bd) * yf_free;
  }
  const double u = (v_free - g * y_read_free) / (1.0 + g * D);
  return u < c.umin ? c.umin : (u > c.umax ? c.umax : u);
}

// The closed-form solve above holds for the linear loop only: a plant with feedthrough D
// (!= 0) together with an input characteristic or a compensator is refused, naming the
// ClosedLoopOptions field. Defined in closed_loop.cpp; the simulation and the tuner's cost
// both call it. @throws identune::InvalidInput.
void RequireLinearFeedthrough(double D, const ClosedLoopOptions& options);

}  // namespace identune::design::detail
