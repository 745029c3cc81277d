#include "identune/design/tracking_cost.h"

#include <array>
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

}  // namespace

namespace {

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
      compensator_(options.compensator) {
  ThrowIfInvalid(options);
  if (options.noise_sd != 0.0 || options.load_disturbance != 0.0) {
    throw InvalidInput(
        "TrackingCost: ClosedLoopOptions has measurement noise or a load disturbance; the "
        "cost is of the noise-free, undisturbed loop");
  }
  if (plant_.delay_samples() == 0 && plant_.fractional_delay_s() == 0.0) {
    feedthrough_ = plant_.D();
  }
  detail::RequireLinearFeedthrough(feedthrough_, options);
  reference_ = options.reference.empty() ? std::vector<double>(options.samples(), 1.0)
                                         : options.reference;
  flat_ = analysis::Flatten(plant_);
}

// PlantStepper's FreeOutput and Advance (analysis/simulation.cpp) and the closed loop of
// closed_loop.cpp, operation for operation (the feedthrough solve of pid_step.h included),
// with the delay line in a ring of d + 1 inputs:
// before sample k overwrites slot k mod (d+1), that slot holds u[k-d-1] and the next one
// u[k-d].
template <int kN, bool kNonlinear>
double TrackingCost::Run(const PidCoefficients& coefficients) const {
  const int n = kN > 0 ? kN : plant_.state_dimension();
  const std::size_t d = static_cast<std::size_t>(plant_.delay_samples());
  const std::size_t ring_size = d + 1;
  // Left uninitialised on purpose: only ring[0, ring_size) is used, zeroed just below;
  // zeroing all 32 KiB would add 1.4 us (13 %) to every candidate the GA evaluates.
  // NOLINTNEXTLINE(cppcoreguidelines-pro-type-member-init)
  std::array<double, kMaxStackDelay + 1> stack_ring;
  std::vector<double> heap_ring;
  double* ring = stack_ring.data();
  if (ring_size > stack_ring.size()) {
    heap_ring.resize(ring_size);
    ring = heap_ring.data();
  }
  for (std::size_t i = 0; i < ring_size; ++i) ring[i] = 0.0;
  std::array<double, 3> x_stack{}, next_stack{};
  std::vector<double> x_heap, next_heap;
  double* x = x_stack.data();
  double* next = next_stack.data();
  if (kN == 0) {
    x_heap.assign(static_cast<std::size_t>(n), 0.0);
    next_heap.assign(static_cast<std::size_t>(n), 0.0);
    x = x_heap.data();
    next = next_heap.data();
  }
  const double* phi = flat_.phi.data();
  const double* gamma_a = flat_.gamma_a.data();
  const double* gamma_b = flat_.gamma_b.data();
  const double* c = flat_.c.data();
  const double D = feedthrough_ != 0.0 ? 0.0 : plant_.D();  // of the delayed input
  const double feedthrough = feedthrough_;
  if (feedthrough != 0.0 && !detail::FeedthroughLoopIsWellPosed(coefficients, feedthrough)) {
    return HUGE_VAL;
  }
  const bool fraction = plant_.fractional_delay_s() > 0.0;
  const double Ts = plant_.Ts();
  detail::PidState pid;  // Reset(0): the plant starts at rest
  double ise = 0.0;
  std::size_t slot = 0;  // k mod (d + 1)
  const std::size_t count = reference_.size();
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t following = slot + 1 == ring_size ? 0 : slot + 1;
    const double u_old = ring[slot];        // u[k-d-1] (0 before the start)
    const double u_next = ring[following];  // u[k-d]  (when d > 0)
    double y = analysis::StateOutput(n, c, x);
    if (D != 0.0) y += D * (fraction ? u_old : u_next);
    const double r = reference_[k];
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
    const double u_new = d == 0 ? u : u_next;
    analysis::AdvanceState(n, phi, gamma_a, gamma_b, x, u_old, u_new, next);
    for (int i = 0; i < n; ++i) x[i] = next[i];
    ring[slot] = u;
    slot = following;
    const double e = r - y;
    ise += Ts * e * e;
  }
  return std::isfinite(ise) ? ise : HUGE_VAL;
}

template <bool kNonlinear>
double TrackingCost::Dispatch(const PidCoefficients& c) const {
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

double TrackingCost::Ise(const PidCoefficients& c) const {
  // The linear loop keeps its own instantiation: not a branch more per sample than before.
  return plant_input_.IsIdentity() && !compensator_ ? Dispatch<false>(c) : Dispatch<true>(c);
}

}  // namespace identune::design
