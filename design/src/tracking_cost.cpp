#include "identune/design/tracking_cost.h"

#include <cmath>
#include <cstddef>
#include <utility>

#include "identune/analysis/error.h"
#include "identune/analysis/plant_step.h"
#include "identune/design/closed_loop.h"
#include "pid_step.h"

namespace identune::design {
namespace {

constexpr int kMaxStackDelay = 4096;  // samples of deadtime kept on the stack

ClosedLoopOptions LinearLoop(double Ts, double horizon_s, std::vector<double> reference) {
  ClosedLoopOptions options;
  options.Ts = Ts;
  options.horizon_s = horizon_s;
  options.reference = std::move(reference);
  return options;
}

}  // namespace

TrackingCost::TrackingCost(const analysis::TransferFunction& plant, double Ts, double horizon_s,
                           std::vector<double> reference)
    : TrackingCost(plant, LinearLoop(Ts, horizon_s, std::move(reference))) {}

TrackingCost::TrackingCost(const analysis::TransferFunction& plant,
                           const ClosedLoopOptions& options)
    : plant_(plant, options.Ts > 0.0 && std::isfinite(options.Ts) ? options.Ts : 1.0),
      plant_input_(options.plant_input),
      compensator_(options.compensator),
      load_(options.load_disturbance),
      load_time_s_(options.load_disturbance_time_s) {
  ThrowIfInvalid(options);
  if (options.noise_sd != 0.0) {
    throw InvalidInput(
        "TrackingCost: ClosedLoopOptions has measurement noise; the cost is of the "
        "noise-free loop");
  }
  if (analysis::DelayOf(plant_).direct()) feedthrough_ = plant_.D();
  detail::RequireLinearFeedthrough(feedthrough_, options);
  reference_ = options.reference.empty() ? std::vector<double>(options.samples(), 1.0)
                                         : options.reference;
  flat_ = analysis::Flatten(plant_);
}

// The closed loop of closed_loop.cpp, operation for operation (the feedthrough solve of
// pid_step.h included), on the plant stepper that PlantStepper runs.
template <int kN, bool kNonlinear>
TrackingCost::Costs TrackingCost::Run(const PidCoefficients& coefficients) const {
  const double feedthrough = feedthrough_;
  if (feedthrough != 0.0 && !detail::FeedthroughLoopIsWellPosed(coefficients, feedthrough)) {
    return {HUGE_VAL, HUGE_VAL};
  }
  analysis::DelayedPlantStepper<kN, kMaxStackDelay + 1> plant(plant_, flat_);  // at rest
  const double Ts = plant_.Ts();
  detail::PidState pid;  // Reset(0): the plant starts at rest
  double ise = 0.0, iae = 0.0;
  const std::size_t count = reference_.size();
  for (std::size_t k = 0; k < count; ++k) {
    double y = plant.FreeOutput();
    const double r = reference_[k];
    // SimulateClosedLoop's disturbance, term for term; none keeps the undisturbed loop's
    // arithmetic.
    const double disturbance =
        load_ != 0.0 && static_cast<double>(k) * Ts >= load_time_s_ ? load_ : 0.0;
    if (disturbance != 0.0 && feedthrough != 0.0) y += feedthrough * disturbance;
    if (feedthrough != 0.0) {
      y = y + feedthrough * detail::FeedthroughInput(coefficients, pid, r, y, feedthrough);
    }
    double u = 0.0;  // the plant's input: v = dz(u - u0) of the applied u when nonlinear
    if constexpr (kNonlinear) {
      const double applied =
          compensator_ ? detail::PidStep(coefficients, pid, r, y,
                                         [this](double v) { return Compensate(*compensator_, v); })
                       : detail::PidStep(coefficients, pid, r, y);
      u = plant_input_(applied);
    } else {
      u = detail::PidStep(coefficients, pid, r, y);
    }
    plant.Advance(disturbance != 0.0 ? u + disturbance : u);
    const double e = r - y;
    ise += Ts * e * e;
    iae += Ts * std::abs(e);
  }
  return {std::isfinite(ise) ? ise : HUGE_VAL, std::isfinite(iae) ? iae : HUGE_VAL};
}

template <bool kNonlinear>
TrackingCost::Costs TrackingCost::Dispatch(const PidCoefficients& c) const {
  switch (plant_.state_dimension()) {
    case 1:
      return Run<1, kNonlinear>(c);
    case 2:
      return Run<2, kNonlinear>(c);
    case 3:
      return Run<3, kNonlinear>(c);
    default:
      return Run<0, kNonlinear>(c);
  }
}

TrackingCost::Costs TrackingCost::Evaluate(const PidCoefficients& c) const {
  // The linear loop keeps its own instantiation: not a branch more per sample than before.
  return plant_input_.IsIdentity() && !compensator_ ? Dispatch<false>(c) : Dispatch<true>(c);
}

double TrackingCost::Ise(const PidCoefficients& c) const { return Evaluate(c).ise; }

}  // namespace identune::design
