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

// The refined PID (refined_pid.h's algorithm, pid_step.h) as Run drives it.
struct PidController {
  PidCoefficients c;
  detail::PidState state;  // Reset(0): the plant starts at rest, so y0 = 0

  double Step(double r, double y) { return detail::PidStep(c, state, r, y); }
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

// u = r / K, without feedback.
struct InverseGain {
  double K;

  double Step(double r, double /*y*/) const { return r / K; }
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
  if (D != 0.0) controller.RequireSolvable(D);
  ClosedLoopResponse response;
  response.r = Reference(options);
  const std::size_t n = response.r.size();
  response.time.resize(n);
  response.y.resize(n);
  response.u.resize(n);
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
    const double u = controller.Step(response.r[k], measured);
    stepper.Advance(u + disturbance);
    response.time[k] = t;
    response.y[k] = y;
    response.u[k] = u;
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
  return true;
}

std::size_t ClosedLoopOptions::samples() const {
  return static_cast<std::size_t>(std::llround(horizon_s / Ts));
}

ClosedLoopResponse SimulateClosedLoop(const analysis::TransferFunction& plant,
                                      const PidGains& gains, const ClosedLoopOptions& options) {
  PidController pid{Discretize(gains, options.Ts), {}};
  return Run(plant, options, pid);
}

ClosedLoopResponse SimulateWithoutController(const analysis::TransferFunction& plant,
                                             const ClosedLoopOptions& options) {
  const auto K = plant.StaticGain();
  if (!K || *K == 0.0) {
    throw InvalidInput("the plant has no finite non-zero static gain to invert");
  }
  InverseGain controller{*K};
  return Run(plant, options, controller);
}

}  // namespace identune::design
