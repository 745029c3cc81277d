#include "identune/design/tuning_objective.h"

#include <cmath>

#include "identune/design/tracking_cost.h"

namespace identune::design {

double ObjectiveValues::Of(TuningObjective o) const {
  switch (o) {
    case TuningObjective::kSetpointIse:
      return setpoint_ise;
    case TuningObjective::kSetpointIae:
      return setpoint_iae;
    case TuningObjective::kLoadIae:
      return load_iae;
    case TuningObjective::kLoadIse:
      return load_ise;
    case TuningObjective::kLoadIe:
      return load_ie;
  }
  return HUGE_VAL;
}

ClosedLoopOptions LoadLoop(const ClosedLoopOptions& loop) {
  ClosedLoopOptions load = loop;
  load.reference.assign(loop.samples(), 0.0);
  load.load_disturbance = 1.0;
  load.load_disturbance_time_s = 0.0;
  return load;
}

ObjectiveValues EvaluateObjectives(const analysis::TransferFunction& plant, const PidGains& gains,
                                   const ClosedLoopOptions& loop) {
  const PidCoefficients c = Discretize(gains, loop.Ts);
  const TrackingCost::Costs setpoint = TrackingCost(plant, loop).Evaluate(c);
  const TrackingCost::Costs load = TrackingCost(plant, LoadLoop(loop)).Evaluate(c);
  ObjectiveValues v;
  v.setpoint_ise = setpoint.ise;
  v.setpoint_iae = setpoint.iae;
  v.load_ise = load.ise;
  v.load_iae = load.iae;
  v.load_ie = gains.Ti() / gains.Kp();
  return v;
}

}  // namespace identune::design
