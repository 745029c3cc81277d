#include "identune/analysis/zoh_kernel.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "identune/analysis/discretization.h"

namespace identune::analysis {
namespace {

// The generic kernel and SampledPlant (Eigen's matrix exponential) are two independent
// computations of the same matrices.
TEST(DiscretiseAllPole, MatchesSampledPlantForThirdOrderWithFractionalDelay) {
  const std::array<double, 3> a = {60.0, 1100.0, 6000.0};
  const double theta = 0.0237, Ts = 0.001;
  const auto zoh = DiscretiseAllPole<double, 3>(a, theta, Ts);
  const SampledPlant plant(TransferFunction({6000}, {1, 60, 1100, 6000}, theta), Ts);
  EXPECT_EQ(zoh.delay_samples, plant.delay_samples());
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(zoh.phi[i * 3 + j], plant.Phi()(i, j), 1e-13);
    EXPECT_NEAR(zoh.gamma_a[i], plant.Gamma_a()(i), 1e-16);
    EXPECT_NEAR(zoh.gamma_b[i], plant.Gamma_b()(i), 1e-16);
  }
}

TEST(DiscretiseAllPole, HandlesStiffPaperModelNeedingManySquarings) {
  // a = (81.15, 1813) at Ts = 0.05 s: ||A Ts|| ~ 90, seven halvings before the series.
  const std::array<double, 2> a = {81.15, 1813.0};
  const auto zoh = DiscretiseAllPole<double, 2>(a, 0.0188, 0.05);
  const SampledPlant plant(TransferFunction({1778}, {1, 81.15, 1813}, 0.0188), 0.05);
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) EXPECT_NEAR(zoh.phi[i * 2 + j], plant.Phi()(i, j), 1e-13);
    EXPECT_NEAR(zoh.gamma_a[i], plant.Gamma_a()(i), 1e-15);
    EXPECT_NEAR(zoh.gamma_b[i], plant.Gamma_b()(i), 1e-15);
  }
}

TEST(SplitDelay, SnapsAQuotientJustBelowAWholeNumber) {
  const DelaySplit split = SplitDelay(0.3, 0.1);
  EXPECT_EQ(split.delay_samples, 3);
  EXPECT_EQ(split.fraction_s, 0.0);
  const DelaySplit other = SplitDelay(0.0237, 0.01);
  EXPECT_EQ(other.delay_samples, 2);
  EXPECT_NEAR(other.fraction_s, 0.0037, 1e-15);
}

}  // namespace
}  // namespace identune::analysis
