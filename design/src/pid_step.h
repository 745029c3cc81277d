// The refined PID's one-sample algorithm (refined_pid.h), the single definition that
// RefinedPid::Step and the tuner's fast loop (tracking_cost.cpp) both inline. It must only
// be included by design sources, which are compiled with -ffp-contract=off, so that it
// rounds exactly as the exported C header does.
#pragma once

#include "identune/design/refined_pid.h"

namespace identune::design::detail {

struct PidState {
  double I = 0.0, D = 0.0, y_prev = 0.0;
};

inline double PidStep(const PidCoefficients& c, PidState& s, double r, double y) {
  const double P = c.Kp * (c.b * r - y);
  s.D = c.ad * s.D - c.bd * (y - s.y_prev);
  const double v = P + s.I + s.D;
  const double u = v < c.umin ? c.umin : (v > c.umax ? c.umax : v);
  s.I = s.I + c.bi * (r - y) + c.ao * (u - v);
  s.y_prev = y;
  return u;
}

}  // namespace identune::design::detail
