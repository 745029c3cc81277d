#include "identune/analysis/simulation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "identune/analysis/error.h"

namespace identune::analysis {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(StepResponse, MatchesAnalyticFirstOrderWithFractionalDelay) {
  // y(t) = K (1 - e^(-(t - theta)/tau)) for t >= theta, 0 before.
  const double K = 2.0, tau = 0.05, theta = 0.0123, Ts = 0.001;
  const auto y = StepResponse(TransferFunction({K}, {tau, 1.0}, theta), Ts, 300);
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double t = static_cast<double>(k) * Ts;
    const double expected = t < theta ? 0.0 : K * (1.0 - std::exp(-(t - theta) / tau));
    EXPECT_NEAR(y[k], expected, 1e-12) << "k = " << k;
  }
}

TEST(StepResponse, MatchesAnalyticUnderdampedSecondOrderWithFractionalDelay) {
  // b0/(s^2 + a1 s + a0) with wn = 10, zeta = 0.2:
  // y = K [1 - e^(-zeta wn t') (cos(wd t') + zeta/sqrt(1 - zeta^2) sin(wd t'))], t' = t - theta.
  const double b0 = 100.0, a1 = 4.0, a0 = 100.0, theta = 0.0337, Ts = 0.002;
  const double wn = 10.0, zeta = 0.2, wd = wn * std::sqrt(1.0 - zeta * zeta), K = b0 / a0;
  const auto y = StepResponse(TransferFunction({b0}, {1.0, a1, a0}, theta), Ts, 1000);
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double t = static_cast<double>(k) * Ts - theta;
    const double expected =
        t < 0.0 ? 0.0
                : K * (1.0 - std::exp(-zeta * wn * t) *
                                 (std::cos(wd * t) +
                                  zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * t)));
    EXPECT_NEAR(y[k], expected, 1e-12) << "k = " << k;
  }
}

TEST(StepResponse, BiproperPlantPassesTheStepThroughAfterTheDelay) {
  // (s + 2)/(s + 1) = 1 + 1/(s + 1): step response 2 - e^(-(t - theta)) for t >= theta.
  const double theta = 0.25, Ts = 0.1;
  const auto y = StepResponse(TransferFunction({1, 2}, {1, 1}, theta), Ts, 10);
  EXPECT_EQ(y[0], 0.0);
  EXPECT_EQ(y[2], 0.0);  // t = 0.2 < theta
  for (std::size_t k = 3; k < y.size(); ++k) {
    const double t = static_cast<double>(k) * Ts;
    EXPECT_NEAR(y[k], 2.0 - std::exp(-(t - theta)), 1e-13) << k;
  }
}

// Independent reference: classical RK4 on the output-derivative form
// y''' + a2 y'' + a1 y' + a0 y = b0 u(t - theta), with a step h that divides both Ts and
// theta so the delayed held input is constant over every step.
std::vector<double> Rk4Reference(const std::array<double, 4>& den, double b0,
                                 const std::vector<double>& u, double Ts, int steps_per_sample,
                                 int delay_steps) {
  const double h = Ts / steps_per_sample;
  std::array<double, 3> z{0.0, 0.0, 0.0};
  auto f = [&](const std::array<double, 3>& s, double input) {
    return std::array<double, 3>{s[1], s[2],
                                 -den[3] * s[0] - den[2] * s[1] - den[1] * s[2] + b0 * input};
  };
  std::vector<double> y(u.size());
  const int total = static_cast<int>(u.size()) * steps_per_sample;
  for (int m = 0; m < total; ++m) {
    if (m % steps_per_sample == 0) y[static_cast<std::size_t>(m / steps_per_sample)] = z[0];
    const int source = m - delay_steps;
    const double input = source < 0 ? 0.0 : u[static_cast<std::size_t>(source / steps_per_sample)];
    auto add = [](const std::array<double, 3>& a, const std::array<double, 3>& b, double c) {
      return std::array<double, 3>{a[0] + c * b[0], a[1] + c * b[1], a[2] + c * b[2]};
    };
    const auto k1 = f(z, input);
    const auto k2 = f(add(z, k1, h / 2), input);
    const auto k3 = f(add(z, k2, h / 2), input);
    const auto k4 = f(add(z, k3, h), input);
    for (int i = 0; i < 3; ++i) z[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }
  return y;
}

TEST(Simulate, DelayOf237HundredthsOfASampleMatchesFineStepReference) {
  const double Ts = 0.01;
  const std::array<double, 4> den = {1.0, 60.0, 1100.0, 6000.0};  // (s+10)(s+20)(s+30)
  const double b0 = 6000.0;
  std::mt19937 rng(7);
  std::vector<double> u(200);
  for (std::size_t k = 0; k < u.size(); ++k) {
    u[k] = k % 10 == 0 ? static_cast<double>(rng() % 1000) / 200.0 : u[k - 1];
  }
  const double theta = 2.37 * Ts;
  const auto y =
      Simulate(SampledPlant(TransferFunction({b0}, {den.begin(), den.end()}, theta), Ts), u);
  const auto reference = Rk4Reference(den, b0, u, Ts, 100, 237);
  for (std::size_t k = 0; k < u.size(); ++k) {
    EXPECT_NEAR(y[k], reference[k], 1e-8) << "k = " << k;  // RK4 error ~ (30 h)^4
  }
  // The output starts moving exactly after 2.37 samples: zero up to k = 2.
  EXPECT_EQ(y[2], 0.0);
  EXPECT_GT(std::abs(y[3]), 0.0);
}

TEST(Simulate, StartsAtSteadyStateAndStaysThere) {
  const TransferFunction g({1778}, {1, 81.15, 1813}, 0.0188);
  const SampledPlant plant(g, 0.001);
  const double u0 = 3.0;
  const std::vector<double> u(500, u0);
  const auto y = Simulate(plant, u, {SteadyState(plant, u0), u0});
  for (const double value : y) EXPECT_NEAR(value, *g.StaticGain() * u0, 1e-11);
}

TEST(Simulate, WritesIntoCallerBufferAndRejectsWrongSize) {
  const SampledPlant plant(TransferFunction({1}, {1, 1}), 0.1);
  const std::vector<double> u(5, 1.0);
  std::vector<double> y(4);
  EXPECT_THAT([&] { Simulate(plant, u, y); },
              ThrowsMessage<InvalidInput>(HasSubstr("output buffer has 4 samples, input 5")));
  Eigen::VectorXd wrong(3);
  EXPECT_THAT(
      [&] {
        Simulate(plant, u, {wrong, 0.0});
      },
      ThrowsMessage<InvalidInput>(HasSubstr("initial state has 3 entries")));
}

TEST(Simulate, HandlesHigherOrderThanTheUnrolledKernels) {
  // Order 5 takes the general kernel. Step response of 1/(s + 1)^5 in closed form:
  // y(t) = 1 - e^(-t) sum_{k<5} t^k/k!.
  const TransferFunction g({1}, {1, 5, 10, 10, 5, 1});
  const auto y = StepResponse(g, 0.05, 201);
  const double t = 10.0;
  double sum = 0.0, term = 1.0;
  for (int k = 0; k < 5; ++k) {
    sum += term;
    term *= t / (k + 1);
  }
  EXPECT_NEAR(y.back(), 1.0 - std::exp(-t) * sum, 1e-10);
}

TEST(SteadyState, RejectsIntegratingPlant) {
  const SampledPlant plant(TransferFunction({1}, {1, 0}), 0.1);
  EXPECT_THAT([&] { SteadyState(plant, 1.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("pole at s = 0")));
}

}  // namespace
}  // namespace identune::analysis

namespace identune::analysis {
namespace {

TEST(PlantStepper, ReproducesBatchSimulationSampleBySample) {
  const SampledPlant plant(TransferFunction({6000}, {1, 60, 1100, 6000}, 0.0237), 0.01);
  std::vector<double> u(80);
  for (std::size_t k = 0; k < u.size(); ++k) u[k] = std::sin(0.3 * static_cast<double>(k)) + 0.5;
  const InitialState start{SteadyState(plant, 0.5), 0.5};
  const auto batch = Simulate(plant, u, start);
  PlantStepper stepper(plant, start);
  for (std::size_t k = 0; k < u.size(); ++k) {
    EXPECT_NEAR(stepper.Output(), batch[k], 1e-13) << k;
    stepper.Advance(u[k]);
  }
}

TEST(PlantStepper, BiproperPlantWithDelayReadsTheDelayedInput) {
  const SampledPlant plant(TransferFunction({1, 2}, {1, 1}, 0.25), 0.1);
  const std::vector<double> u(10, 1.0);
  const auto batch = Simulate(plant, u);
  PlantStepper stepper(plant);
  for (std::size_t k = 0; k < u.size(); ++k) {
    EXPECT_NEAR(stepper.Output(), batch[k], 1e-14) << k;
    stepper.Advance(u[k]);
  }
}

TEST(PlantStepper, BiproperPlantWithoutDeadtimeSplitsTheOutputAtTheCurrentInput) {
  // (s + 2)/(s + 1) = 1 + 1/(s + 1): D = 1 reaches y[k] from u[k] itself; the batch
  // simulation, which knows u[k], is the reference for FreeOutput() + D u[k].
  const SampledPlant plant(TransferFunction({1, 2}, {1, 1}), 0.1);
  std::vector<double> u(12);
  for (std::size_t k = 0; k < u.size(); ++k) u[k] = std::cos(0.7 * static_cast<double>(k));
  const auto batch = Simulate(plant, u);
  PlantStepper stepper(plant);
  EXPECT_EQ(stepper.feedthrough(), 1.0);
  EXPECT_THAT([&] { (void)stepper.Output(); },
              ThrowsMessage<InvalidInput>(HasSubstr("FreeOutput() + feedthrough() u[k]")));
  for (std::size_t k = 0; k < u.size(); ++k) {
    EXPECT_NEAR(stepper.FreeOutput() + stepper.feedthrough() * u[k], batch[k], 1e-14) << k;
    stepper.Advance(u[k]);
  }
  const SampledPlant delayed(TransferFunction({1, 2}, {1, 1}, 0.25), 0.1);
  EXPECT_EQ(PlantStepper(delayed).feedthrough(), 0.0);  // y[k] reads an earlier input
}

}  // namespace
}  // namespace identune::analysis
