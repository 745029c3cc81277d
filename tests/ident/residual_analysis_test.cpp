#include "identune/ident/residual_analysis.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <vector>

#include "identune/analysis/error.h"
#include "white_noise.h"

namespace identune::ident {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

using testing::WhiteNoise;

TEST(ResidualTest, WhiteResidualIndependentOfInputHasFewLagsOutsideTheBand) {
  // Under the null hypothesis each lag is outside with probability 1 %: 0.25 of 25 and 0.51
  // of 51 expected; P(more than 2 of 25) = 0.2 % and P(more than 3 of 51) = 0.2 %.
  const std::vector<double> e = WhiteNoise(5000, 1), u = WhiteNoise(5000, 2);
  const ResidualTest test = TestResiduals(e, u);
  ASSERT_EQ(test.autocorrelation.size(), 26u);
  ASSERT_EQ(test.cross_correlation.size(), 51u);
  EXPECT_EQ(test.autocorrelation[0], 1.0);
  EXPECT_DOUBLE_EQ(test.band_99, 2.576 / std::sqrt(5000.0));
  EXPECT_LE(test.autocorrelation_lags_outside, 2);
  EXPECT_LE(test.cross_correlation_lags_outside, 3);
}

TEST(ResidualTest, AutoregressiveResidualHasLagOneNearItsPoleAndMostLagsOutside) {
  // e[k] = 0.8 e[k-1] + w[k]: r_e(tau) = 0.8^tau, above the band 2.576/100 up to tau = 16.
  // The estimate of r_e(1) has standard deviation sqrt(1 - 0.8^2)/sqrt(N) = 0.006; 4/sqrt(N)
  // = 0.04 is a wide, safe tolerance.
  const std::size_t n = 10'000;
  const std::vector<double> w = WhiteNoise(n, 3), u = WhiteNoise(n, 4);
  std::vector<double> e(n);
  double previous = 0.0;
  for (std::size_t k = 0; k < n; ++k) e[k] = previous = 0.8 * previous + w[k];
  const ResidualTest test = TestResiduals(e, u);
  EXPECT_NEAR(test.autocorrelation[1], 0.8, 4.0 / std::sqrt(static_cast<double>(n)));
  EXPECT_NEAR(test.autocorrelation[2], 0.64, 6.0 / std::sqrt(static_cast<double>(n)));
  EXPECT_GE(test.autocorrelation_lags_outside, 14);
}

TEST(ResidualTest, ResidualFollowingTheInputByThreeSamplesShowsAtLagPlusThree) {
  // e[k] = u[k-3] + v[k] with unit-variance u and v: r_eu(+3) = 1/sqrt(2) = 0.707, the
  // estimate's standard deviation is about 1/sqrt(N) = 0.014; every other lag is 0.
  const std::size_t n = 5000;
  const std::vector<double> u = WhiteNoise(n, 5), v = WhiteNoise(n, 6);
  std::vector<double> e(n);
  for (std::size_t k = 0; k < n; ++k) e[k] = (k >= 3 ? u[k - 3] : 0.0) + v[k];
  const int max_lag = 10;
  const ResidualTest test = TestResiduals(e, u, max_lag);
  ASSERT_EQ(test.cross_correlation.size(), 21u);
  const auto largest =
      std::max_element(test.cross_correlation.begin(), test.cross_correlation.end(),
                       [](double a, double b) { return std::abs(a) < std::abs(b); });
  EXPECT_EQ(largest - test.cross_correlation.begin() - max_lag, 3);  // tau = +3
  EXPECT_NEAR(test.cross_correlation[max_lag + 3], 1.0 / std::sqrt(2.0), 0.05);
  EXPECT_LT(std::abs(test.cross_correlation[max_lag - 3]), test.band_99);
  EXPECT_GE(test.cross_correlation_lags_outside, 1);
  EXPECT_LE(test.cross_correlation_lags_outside, 4);
}

TEST(ResidualTest, MatchesHandComputedNormalisation) {
  // e = {1, 2, 3, 4} - 2.5 = {-1.5, -0.5, 0.5, 1.5}, sum e^2 = 5.
  // u = {1, 0, 0, 0} - 0.25 = {0.75, -0.25, -0.25, -0.25}, sum u^2 = 0.75.
  // r_e(1)   = (-0.5*-1.5 + 0.5*-0.5 + 1.5*0.5) / 5 = 1.25 / 5 = 0.25
  // r_eu(-1) = (e0 u1 + e1 u2 + e2 u3) = (0.375 + 0.125 - 0.125) = 0.375  / sqrt(3.75)
  // r_eu(0)  = (-1.125 + 0.125 - 0.125 - 0.375)                  = -1.5  / sqrt(3.75)
  // r_eu(+1) = (e1 u0 + e2 u1 + e3 u2) = (-0.375 - 0.125 - 0.375) = -0.875 / sqrt(3.75)
  const std::vector<double> e = {1.0, 2.0, 3.0, 4.0}, u = {1.0, 0.0, 0.0, 0.0};
  const ResidualTest test = TestResiduals(e, u, 1);
  const double scale = std::sqrt(3.75);
  ASSERT_EQ(test.autocorrelation.size(), 2u);
  EXPECT_DOUBLE_EQ(test.autocorrelation[1], 0.25);
  ASSERT_EQ(test.cross_correlation.size(), 3u);
  EXPECT_DOUBLE_EQ(test.cross_correlation[0], 0.375 / scale);
  EXPECT_DOUBLE_EQ(test.cross_correlation[1], -1.5 / scale);
  EXPECT_DOUBLE_EQ(test.cross_correlation[2], -0.875 / scale);
  EXPECT_DOUBLE_EQ(test.band_99, 1.288);  // 2.576 / sqrt(4)
  EXPECT_EQ(test.autocorrelation_lags_outside, 0);
  EXPECT_EQ(test.cross_correlation_lags_outside, 0);
}

TEST(ResidualTest, CountsLagsOutsideTheBandExactly) {
  // e = u = +1, -1, ... (16 samples, mean 0): r(tau) = (-1)^tau (16 - |tau|)/16, so
  // r(+-1) = -0.9375, r(+-2) = 0.875, r_eu(0) = 1, all beyond 2.576/4 = 0.644.
  std::vector<double> x(16);
  for (std::size_t k = 0; k < x.size(); ++k) x[k] = k % 2 == 0 ? 1.0 : -1.0;
  const ResidualTest test = TestResiduals(x, x, 2);
  EXPECT_DOUBLE_EQ(test.autocorrelation[1], -0.9375);
  EXPECT_DOUBLE_EQ(test.autocorrelation[2], 0.875);
  EXPECT_THAT(test.cross_correlation,
              ::testing::Pointwise(::testing::DoubleEq(), {0.875, -0.9375, 1.0, -0.9375, 0.875}));
  EXPECT_EQ(test.autocorrelation_lags_outside, 2);
  EXPECT_EQ(test.cross_correlation_lags_outside, 5);
}

TEST(ResidualTest, RejectsRecordsOfDifferentLength) {
  const std::vector<double> e = WhiteNoise(200, 1), u = WhiteNoise(199, 2);
  EXPECT_THAT([&] { TestResiduals(e, u); },
              ThrowsMessage<InvalidInput>(HasSubstr("200 residuals and 199 input samples")));
}

TEST(ResidualTest, RejectsRecordShorterThanFourTimesTheLargestLag) {
  const std::vector<double> e = WhiteNoise(99, 1), u = WhiteNoise(99, 2);
  EXPECT_THAT([&] { TestResiduals(e, u, 25); },
              ThrowsMessage<InvalidInput>(HasSubstr("at least 4 max_lag = 100 samples, got 99")));
  EXPECT_NO_THROW(TestResiduals(e, u, 24));
}

TEST(ResidualTest, RejectsMaxLagBelowOne) {
  const std::vector<double> e = WhiteNoise(100, 1), u = WhiteNoise(100, 2);
  EXPECT_THAT([&] { TestResiduals(e, u, 0); },
              ThrowsMessage<InvalidInput>(HasSubstr("max_lag must be >= 1, got 0")));
}

TEST(ResidualTest, RejectsConstantResidualOrInput) {
  const std::vector<double> constant(100, 0.5), noise = WhiteNoise(100, 1);
  EXPECT_THAT([&] { TestResiduals(constant, noise); },
              ThrowsMessage<InvalidInput>(HasSubstr("the residual is constant (0.5)")));
  EXPECT_THAT([&] { TestResiduals(noise, constant); },
              ThrowsMessage<InvalidInput>(HasSubstr("the input is constant (0.5)")));
}

TEST(ResidualTest, RejectsNonFiniteSample) {
  std::vector<double> e = WhiteNoise(100, 1);
  const std::vector<double> u = WhiteNoise(100, 2);
  e[42] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT([&] { TestResiduals(e, u); },
              ThrowsMessage<InvalidInput>(HasSubstr("residual[42] = nan is not a finite number")));
}

}  // namespace
}  // namespace identune::ident
