#include "identune/design/closed_loop.h"

#include <fmt/format.h>

#include <cmath>
#include <utility>

#include "identune/analysis/discretization.h"
#include "identune/analysis/error.h"
#include "identune/analysis/random.h"
#include "identune/analysis/simulation.h"
#include "pid_step.h"

namespace identune::design {
namespace {

std::vector<double> Reference(const ClosedLoopOptions& options) {
  if (!options.reference.empty()) return options.reference;
  return std::vector<double>(options.samples(), 1.0);
}

// The refined PID (refined_pid.h's algorithm, pid_step.h) as Run drives it, with the
// compensator between its output and the limits when there is one.
struct PidController {
  PidCoefficients c;
  std::optional<InputCompensator> compensator;
  detail::PidState state;  // Reset(0): the plant starts at rest, so y0 = 0

  double Step(double r, double y, double* output) {
    if (!compensator) return detail::PidStep(c, state, r, y, detail::NoCompensation{}, output);
    const InputCompensator& k = *compensator;
    return detail::PidStep(
        c, state, r, y, [&k](double v) { return Compensate(k, v); }, output);
  }
  double FeedthroughInput(double r, double y_read_free, double D) const {
    return detail::FeedthroughInput(c, state, r, y_read_free, D);
  }
  void RequireSolvable(double D) const {
    if (detail::FeedthroughLoopIsWellPosed(c, D)) return;
    const bool limited = c.umin > -HUGE_VAL || c.umax < HUGE_VAL;
    throw InvalidInput(fmt::format(
        "the plant passes u[k] straight to y[k] (D = {}) and 1 + (Kp + bd) D = {}{}: the "
        "sampled loop's equation for u[k] has no unique solution",
        D, 1.0 + (c.Kp + c.bd) * D, limited ? " (output limits need it > 0)" : ""));
  }
};

// c = r / K, without feedback; u = Compensate(c) with a compensator.
struct InverseGain {
  double K = 0.0;
  std::optional<InputCompensator> compensator;

  double Step(double r, double /*y*/, double* output) const {
    const double c = r / K;
    *output = c;
    return compensator ? Compensate(*compensator, c) : c;
  }
  double FeedthroughInput(double r, double /*y_read_free*/, double /*D*/) const { return r / K; }
  void RequireSolvable(double /*D*/) const {}
};

// Runs the loop with `controller` and fills the response and its metrics. Where the plant
// passes u[k] straight to y[k] (PlantStepper::feedthrough), the sample's equation is
// solved first (pid_step.h) and the controller then reads the y it implies.
template <typename Controller>
ClosedLoopResponse Run(const analysis::TransferFunction& plant, const ClosedLoopOptions& options,
                       Controller& controller) {
  ThrowIfInvalid(options);
  const analysis::SampledPlant sampled(plant, options.Ts);
  analysis::PlantStepper stepper(sampled);
  const double D = stepper.feedthrough();
  const bool linear_input = options.plant_input.IsIdentity();
  detail::RequireLinearFeedthrough(D, options);
  if (D != 0.0) controller.RequireSolvable(D);
  ClosedLoopResponse response;
  response.r = Reference(options);
  const std::size_t n = response.r.size();
  response.time.resize(n);
  response.y.resize(n);
  response.u.resize(n);
  response.c.resize(n);
  response.e.resize(n);
  analysis::Random random(options.seed);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * options.Ts;
    const double disturbance =
        t >= options.load_disturbance_time_s ? options.load_disturbance : 0.0;
    double y = 0.0, measured = 0.0;
    if (D == 0.0) {
      y = stepper.Output();
      measured = options.noise_sd > 0.0 ? y + options.noise_sd * random.Normal() : y;
    } else {
      double y_free = stepper.FreeOutput();
      if (disturbance != 0.0) y_free += D * disturbance;
      const double noise = options.noise_sd > 0.0 ? options.noise_sd * random.Normal() : 0.0;
      const double u_solved =
          controller.FeedthroughInput(response.r[k], noise != 0.0 ? y_free + noise : y_free, D);
      y = y_free + D * u_solved;
      measured = noise != 0.0 ? y + noise : y;
    }
    double c = 0.0;
    const double u = controller.Step(response.r[k], measured, &c);
    stepper.Advance((linear_input ? u : options.plant_input(u)) + disturbance);
    response.time[k] = t;
    response.y[k] = y;
    response.u[k] = u;
    response.c[k] = c;
    response.e[k] = response.r[k] - y;
    response.ise += options.Ts * response.e[k] * response.e[k];
    response.iae += options.Ts * std::abs(response.e[k]);
  }
  bool constant = response.r.front() != 0.0;
  for (const double v : response.r) constant = constant && v == response.r.front();
  if (constant) {
    response.step = analysis::ComputeStepInfo(response.y, options.Ts, response.r.front());
  }
  return response;
}

}  // namespace

namespace detail {

void RequireLinearFeedthrough(double D, const ClosedLoopOptions& options) {
  if (D == 0.0 || (options.plant_input.IsIdentity() && !options.compensator)) return;
  throw InvalidInput(fmt::format(
      "the plant passes u[k] straight to y[k] (biproper without deadtime, D = {}) and "
      "ClosedLoopOptions::{} is set: the sample's equation for u[k] is solved in closed "
      "form only for the linear loop, not through a dead zone or offset",
      D, options.plant_input.IsIdentity() ? "compensator" : "plant_input"));
}

}  // namespace detail

bool ClosedLoopOptions::IsValid(std::string* why) const {
  auto fail = [&](std::string message) {
    if (why != nullptr) *why = std::move(message);
    return false;
  };
  if (!std::isfinite(Ts) || Ts <= 0.0) return fail(fmt::format("Ts {} s is not positive", Ts));
  if (!std::isfinite(horizon_s) || horizon_s < 10.0 * Ts) {
    return fail(fmt::format("horizon {} s is shorter than 10 samples of Ts {} s", horizon_s, Ts));
  }
  if (horizon_s / Ts > 1e8) return fail("horizon is more than 10^8 samples");
  if (!reference.empty() && reference.size() != samples()) {
    return fail(
        fmt::format("reference has {} samples, the horizon {}", reference.size(), samples()));
  }
  for (const double v : reference) {
    if (!std::isfinite(v)) return fail("reference holds a value that is not finite");
  }
  if (!std::isfinite(noise_sd) || noise_sd < 0.0) {
    return fail(fmt::format("noise standard deviation {} is not finite and >= 0", noise_sd));
  }
  if (!std::isfinite(load_disturbance) || !std::isfinite(load_disturbance_time_s)) {
    return fail("load disturbance is not finite");
  }
  std::string reason;
  if (!plant_input.IsValid(&reason)) return fail("ClosedLoopOptions::plant_input: " + reason);
  if (compensator && !compensator->IsValid(&reason)) {
    return fail("ClosedLoopOptions::compensator: " + reason);
  }
  return true;
}

std::size_t ClosedLoopOptions::samples() const {
  return static_cast<std::size_t>(std::llround(horizon_s / Ts));
}

ClosedLoopResponse SimulateClosedLoop(const analysis::TransferFunction& plant,
                                      const PidGains& gains, const ClosedLoopOptions& options) {
  PidController pid{Discretize(gains, options.Ts), options.compensator, {}};
  if (options.compensator) {
    RequireLimitsBeyondDeadZone(*options.compensator, pid.c.umin, pid.c.umax);
  }
  return Run(plant, options, pid);
}

ClosedLoopResponse SimulateWithoutController(const analysis::TransferFunction& plant,
                                             const ClosedLoopOptions& options) {
  const auto K = plant.StaticGain();
  if (!K || *K == 0.0) {
    throw InvalidInput("the plant has no finite non-zero static gain to invert");
  }
  InverseGain controller{*K, options.compensator};
  return Run(plant, options, controller);
}

}  // namespace identune::design
