// The tuner's objective, the paper's Eq. 14: ISE = Ts sum_{k=0}^{n-1} (r[k] - y[k])^2 of
// the sampled-data loop of closed_loop.h (refined PID, exact ZOH plant with fractional
// deadtime, from rest, no noise, no disturbance), computed without storing the response.
//
//   const TrackingCost cost(plant, 0.001, 2.0);            // unit step, 2 s at 1 ms
//   double ise = cost.Ise(Discretize(gains, 0.001));
//
// It is the same arithmetic in the same order as SimulateClosedLoop (the test compares bit
// for bit), specialised for plants of order 1 to 3 and without allocation: the tuner
// evaluates it tens of thousands of times. With ClosedLoopOptions::plant_input and a
// compensator it scores the loop with the plant's dead zone and offset, as
// SimulateClosedLoop does with the same options; with ClosedLoopOptions::load_disturbance
// the loop with that load step at the plant input (the load objectives: reference 0, a unit
// step from t = 0). Evaluate gives the IAE = Ts sum |r - y| of the same run too.
#pragma once

#include <optional>
#include <vector>

#include "identune/analysis/discretization.h"
#include "identune/analysis/plant_step.h"
#include "identune/analysis/input_map.h"
#include "identune/analysis/transfer_function.h"
#include "identune/design/closed_loop.h"
#include "identune/design/input_compensator.h"
#include "identune/design/refined_pid.h"

namespace identune::design {

class TrackingCost {
 public:
  /// @param reference  r[k], k = 0..n-1 with n = round(horizon/Ts); empty: a unit step
  /// @throws identune::InvalidInput as ClosedLoopOptions::IsValid.
  TrackingCost(const analysis::TransferFunction& plant, double Ts, double horizon_s,
               std::vector<double> reference = {});
  /// The loop of SimulateClosedLoop(plant, gains, options): Ts, horizon, reference, plant
  /// input map and compensator from `options`.
  /// @throws identune::InvalidInput as ClosedLoopOptions::IsValid, for noise in `options`
  ///         (the cost is of the noise-free loop), and
  ///         as SimulateClosedLoop for a biproper plant without deadtime with an input
  ///         characteristic or compensator.
  TrackingCost(const analysis::TransferFunction& plant, const ClosedLoopOptions& options);

  /// The ISE for controller coefficients at this Ts; +infinity when the response
  /// overflows, and where SimulateClosedLoop refuses the loop (a plant that passes u[k]
  /// straight to y[k] and a controller for which the loop's equation has no unique
  /// solution). Thread-safe.
  double Ise(const PidCoefficients& c) const;
  struct Costs {
    double ise = 0.0, iae = 0.0;
  };
  /// Both integrals of one run; each +infinity where Ise is.
  Costs Evaluate(const PidCoefficients& c) const;

  double Ts() const { return plant_.Ts(); }
  const std::vector<double>& reference() const { return reference_; }

 private:
  template <int kN, bool kNonlinear>
  Costs Run(const PidCoefficients& c) const;
  template <bool kNonlinear>
  Costs Dispatch(const PidCoefficients& c) const;

  analysis::SampledPlant plant_;
  std::vector<double> reference_;
  analysis::FlatPlant flat_;  // the plant's matrices as analysis::AdvanceState reads them
  double feedthrough_ = 0.0;  // PlantStepper::feedthrough: D without deadtime, else 0
  analysis::InputMap plant_input_;
  std::optional<InputCompensator> compensator_;
  double load_ = 0.0, load_time_s_ = 0.0;  // ClosedLoopOptions::load_disturbance(_time_s)
};

}  // namespace identune::design
