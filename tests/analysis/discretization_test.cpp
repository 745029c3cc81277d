#include "identune/analysis/discretization.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "identune/analysis/error.h"
#include "identune/analysis/simulation.h"

namespace identune::analysis {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(SampledPlant, SplitsDeadtimeIntoWholeSamplesAndFraction) {
  const SampledPlant plant(TransferFunction({1778}, {1, 81.15, 1813}, 0.0188), 0.001);
  EXPECT_EQ(plant.delay_samples(), 18);
  EXPECT_NEAR(plant.fractional_delay_s(), 0.0008, 1e-15);
  EXPECT_EQ(plant.state_dimension(), 2);
}

TEST(SampledPlant, DeadtimeThatIsAWholeNumberOfSamplesUpToRoundingHasNoFraction) {
  // 0.3 / 0.1 = 2.9999999999999996 in binary floating point.
  const SampledPlant plant(TransferFunction({1}, {1, 1}, 0.3), 0.1);
  EXPECT_EQ(plant.delay_samples(), 3);
  EXPECT_EQ(plant.fractional_delay_s(), 0.0);
}

TEST(SampledPlant, FirstOrderMatricesMatchClosedForm) {
  // K/(tau s + 1) = (K/tau)/(s + 1/tau): A = -1/tau, B = 1, C = K/tau.
  const double K = 2.0, tau = 0.05, Ts = 0.01, eps = 0.004;
  const SampledPlant plant(TransferFunction({K}, {tau, 1.0}, 3 * Ts + eps), Ts);
  EXPECT_EQ(plant.delay_samples(), 3);
  EXPECT_NEAR(plant.Phi()(0, 0), std::exp(-Ts / tau), 1e-15);
  EXPECT_NEAR(plant.Gamma_b()(0), tau * (1.0 - std::exp(-(Ts - eps) / tau)), 1e-15);
  EXPECT_NEAR(plant.Gamma_a()(0), std::exp(-(Ts - eps) / tau) * tau * (1.0 - std::exp(-eps / tau)),
              1e-15);
  EXPECT_NEAR(plant.C()(0), K / tau, 1e-12);
  EXPECT_EQ(plant.D(), 0.0);
}

TEST(SampledPlant, GammaSumDoesNotDependOnTheFraction) {
  const TransferFunction base({6000}, {1, 60, 1100, 6000});
  const SampledPlant whole(TransferFunction(base.num(), base.den(), 0.0), 0.01);
  for (const double eps : {0.001, 0.005, 0.0099}) {
    const SampledPlant split(TransferFunction(base.num(), base.den(), eps), 0.01);
    EXPECT_LT(((split.Gamma_a() + split.Gamma_b()) - whole.Gamma_b()).norm(), 1e-14) << eps;
    // Phi comes from two different matrix exponentials (the fraction splits the block
    // matrix): they agree to rounding, a few hundred ulps of entries up to ~1 in size
    // (1.2e-13 seen with AVX vectorisation, 1e-13 without).
    EXPECT_LT((split.Phi() - whole.Phi()).norm(), 5e-13) << eps;
  }
}

TEST(SampledPlant, SimulationIsContinuousAsFractionCrossesAWholeSample) {
  const double Ts = 0.01;
  const std::vector<double> u = {1.0, -0.5, 2.0, 0.0, 1.5, 1.5, -1.0, 0.3, 0.0, 0.0, 0.0, 0.0};
  const TransferFunction g({6000}, {1, 60, 1100, 6000});
  auto simulate = [&](double theta) {
    return Simulate(SampledPlant(TransferFunction(g.num(), g.den(), theta), Ts), u);
  };
  const double delta = 1e-9;
  const std::vector<double> below = simulate(2 * Ts - delta);  // d = 1, eps -> Ts
  const std::vector<double> at = simulate(2 * Ts);             // d = 2, eps = 0
  const std::vector<double> above = simulate(2 * Ts + delta);  // d = 2, eps -> 0
  for (std::size_t k = 0; k < u.size(); ++k) {
    // The response moves by about |dy/dt| delta, far below 1e-5.
    EXPECT_NEAR(below[k], at[k], 1e-5) << k;
    EXPECT_NEAR(above[k], at[k], 1e-5) << k;
  }
}

TEST(SampledPlant, RejectsNonPositiveSampleTime) {
  const TransferFunction g({1}, {1, 1});
  EXPECT_THAT([&] { SampledPlant(g, 0.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("sample time Ts 0 s is not positive")));
  EXPECT_THAT([&] { SampledPlant(g, -1.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("not positive")));
}

TEST(SampledPlant, RejectsDelayLineLongerThanTenMillionSamples) {
  EXPECT_THAT(
      [] {
        SampledPlant(TransferFunction({1}, {1, 1}, 100.0), 1e-6);
      },
      ThrowsMessage<InvalidInput>(HasSubstr("samples of Ts")));
}

}  // namespace
}  // namespace identune::analysis
