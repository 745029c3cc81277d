// What the tuner minimises (TuningOptions::objective), and every objective's value for one
// controller, so that a tuning can be read against the others and against its baselines.
//
//   const ObjectiveValues v = EvaluateObjectives(plant, gains, options.closed_loop);
//   double iae = v.Of(TuningObjective::kLoadIae);
//
// The set-point objectives are the paper's Eq. 14 (ISE) and its IAE: the sampled loop of
// closed_loop.h from rest, following the reference of ClosedLoopOptions (a unit step by
// default) over its horizon. The load objectives are of the same loop with the reference 0
// and a unit step load at the plant input from t = 0 (behind a dead zone, as
// ClosedLoopOptions::load_disturbance acts), e = -y, over the same horizon. load-ie is
// IE = |integral of e| = 1/ki = Ti/Kp for a stable loop with integral action (the integral
// itself is -Ti/Kp: the load pushes y up; Astrom and
// Hagglund's MIGO criterion: maximise ki), computed from the gains: it is the integral over
// the infinite horizon, which a finite simulation only approaches.
#pragma once

#include "identune/analysis/transfer_function.h"
#include "identune/design/closed_loop.h"
#include "identune/design/refined_pid.h"

namespace identune::design {

enum class TuningObjective { kSetpointIse, kSetpointIae, kLoadIae, kLoadIse, kLoadIe };

/// Whether the objective is of the load-disturbance response, which b does not change.
inline bool IsLoadObjective(TuningObjective o) {
  return o == TuningObjective::kLoadIae || o == TuningObjective::kLoadIse ||
         o == TuningObjective::kLoadIe;
}

struct ObjectiveValues {
  double setpoint_ise = 0.0, setpoint_iae = 0.0;
  double load_iae = 0.0, load_ise = 0.0;
  double load_ie = 0.0;  ///< Ti/Kp; +infinity without integral action
  double Of(TuningObjective o) const;
};

/// The load loop of `loop`: reference 0 (n samples), a unit load step at t = 0.
ClosedLoopOptions LoadLoop(const ClosedLoopOptions& loop);

/// Each value +infinity where the loop's response overflows (TrackingCost::Ise's rule).
/// @throws identune::InvalidInput as TrackingCost.
ObjectiveValues EvaluateObjectives(const analysis::TransferFunction& plant, const PidGains& gains,
                                   const ClosedLoopOptions& loop);

}  // namespace identune::design
