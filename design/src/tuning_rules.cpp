#include "identune/design/tuning_rules.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "identune/analysis/error.h"
#include "identune/analysis/simulation.h"

namespace identune::design {
namespace {

// The first time the sampled response y crosses `level` (linear interpolation).
std::optional<double> Crossing(const std::vector<double>& y, double Ts, double level) {
  for (std::size_t k = 1; k < y.size(); ++k) {
    if (y[k] >= level && y[k - 1] < level) {
      return Ts * (static_cast<double>(k - 1) + (level - y[k - 1]) / (y[k] - y[k - 1]));
    }
  }
  return std::nullopt;
}

}  // namespace

Fopdt ApproximateFopdt(const analysis::TransferFunction& plant) {
  const std::optional<double> K = plant.StaticGain();
  if (!K || *K == 0.0 || !std::isfinite(*K)) {
    throw InvalidInput("the plant has no finite non-zero static gain (integrating or zero)");
  }
  if (plant.order() == 1 && plant.num().size() == 1) {
    const double a = plant.den()[1];  // den = s + 1/tau
    return {*K, 1.0 / a, plant.delay_s(), "exact (first-order model)"};
  }
  double slowest = HUGE_VAL;
  for (const auto& p : plant.Poles()) {
    if (p.real() >= 0.0) throw InvalidInput("the plant is not stable: no step-response model");
    slowest = std::min(slowest, -p.real());
  }
  // Long enough to settle (10 of the slowest time constants), fine enough to resolve it.
  const double horizon = plant.delay_s() + 10.0 / slowest;
  const double Ts = horizon / 20000.0;
  std::vector<double> y = analysis::StepResponse(plant, Ts, 20001, 1.0 / *K);  // -> 1
  const auto t28 = Crossing(y, Ts, 0.283), t63 = Crossing(y, Ts, 0.632);
  if (!t28 || !t63) {
    throw InvalidInput("the step response does not rise through 28 % and 63 % of its final value");
  }
  const double tau = 1.5 * (*t63 - *t28);
  return {*K, tau, std::max(0.0, *t63 - tau), "two-point (t28, t63)"};
}

RuleResult ZieglerNichols(std::optional<double> Ku, std::optional<double> Tu_s, double N) {
  if (!Ku || !Tu_s) return {std::nullopt, "the plant has no phase crossover (no Ku, Tu)"};
  return {PidGains(0.6 * *Ku, *Tu_s / 2.0, *Tu_s / 8.0, 1.0, N), "ultimate-sensitivity method"};
}

RuleResult Amigo(const Fopdt& m, double N) {
  if (!(m.theta > 0.0)) return {std::nullopt, "AMIGO needs a deadtime theta > 0"};
  const double Kp = (0.2 + 0.45 * m.tau / m.theta) / m.K;
  const double Ti = (0.4 * m.theta + 0.8 * m.tau) / (m.theta + 0.1 * m.tau) * m.theta;
  const double Td = 0.5 * m.theta * m.tau / (0.3 * m.theta + m.tau);
  const double relative_delay = m.theta / (m.theta + m.tau);
  return {PidGains(Kp, Ti, Td, relative_delay <= 0.5 ? 0.0 : 1.0, N),
          fmt::format("FOPDT K {:.4g}, tau {:.4g} s, theta {:.4g} s ({})", m.K, m.tau, m.theta, m.method)};
}

RuleResult Simc(const Fopdt& m, double N) {
  if (!(m.theta > 0.0)) return {std::nullopt, "SIMC with tau_c = theta needs a deadtime theta > 0"};
  const double tau_c = m.theta;
  const double Kp = m.tau / (m.K * (tau_c + m.theta));
  const double Ti = std::min(m.tau, 4.0 * (tau_c + m.theta));
  return {PidGains(Kp, Ti, 0.0, 1.0, N),
          fmt::format("PI, tau_c = theta, FOPDT K {:.4g}, tau {:.4g} s, theta {:.4g} s ({})", m.K, m.tau, m.theta,
                      m.method)};
}

}  // namespace identune::design
