#include "identune/design/closed_loop.h"

#include <fmt/format.h>

#include <cmath>
#include <utility>

#include "identune/analysis/discretization.h"
#include "identune/analysis/error.h"
#include "identune/analysis/random.h"
#include "identune/analysis/simulation.h"

namespace identune::design {
namespace {

std::vector<double> Reference(const ClosedLoopOptions& options) {
  if (!options.reference.empty()) return options.reference;
  return std::vector<double>(options.samples(), 1.0);
}

// Runs the loop with `controller(k, r, y) -> u` and fills the response and its metrics.
template <typename Controller>
ClosedLoopResponse Run(const analysis::TransferFunction& plant, const ClosedLoopOptions& options,
                       Controller&& controller) {
  ThrowIfInvalid(options);
  const analysis::SampledPlant sampled(plant, options.Ts);
  analysis::PlantStepper stepper(sampled);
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
    const double y = stepper.Output();
    const double measured = options.noise_sd > 0.0 ? y + options.noise_sd * random.Normal() : y;
    const double u = controller(response.r[k], measured);
    const double disturbance =
        t >= options.load_disturbance_time_s ? options.load_disturbance : 0.0;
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
  RefinedPid pid(gains, options.Ts);
  pid.Reset(0.0);  // the plant starts at rest, so y0 = 0
  return Run(plant, options, [&](double r, double y) { return pid.Step(r, y); });
}

ClosedLoopResponse SimulateWithoutController(const analysis::TransferFunction& plant,
                                             const ClosedLoopOptions& options) {
  const auto K = plant.StaticGain();
  if (!K || *K == 0.0) {
    throw InvalidInput("the plant has no finite non-zero static gain to invert");
  }
  const double gain = *K;
  return Run(plant, options, [gain](double r, double) { return r / gain; });
}

}  // namespace identune::design
