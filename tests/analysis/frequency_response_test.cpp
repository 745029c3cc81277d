#include "identune/analysis/frequency_response.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "identune/analysis/error.h"

namespace identune::analysis {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kPi = std::numbers::pi;

TEST(FrequencyResponse, MatchesHandComputedFirstOrderWithDelay) {
  // K e^(-theta s)/(tau s + 1), K = 2, tau = 0.5, theta = 0.1, at w = 4 rad/s:
  // |G| = 2/sqrt(1 + 2^2) = 0.894427191, arg G = -atan(2) - 0.4 = -1.507148718 rad.
  const TransferFunction g({2.0}, {0.5, 1.0}, 0.1);
  const std::vector<double> w = {4.0};
  const auto response = FrequencyResponse(g, w);
  EXPECT_NEAR(std::abs(response[0]), 0.894427191, 1e-9);
  EXPECT_NEAR(std::arg(response[0]), -1.507148718, 1e-9);
}

TEST(FrequencyResponse, MatchesHandComputedPaperModelAt10RadPerSecond) {
  // Eq. 19 at w = 10: den = (1813 - 100) + 811.5 j, |den| = sqrt(1713^2 + 811.5^2).
  const TransferFunction g({1778}, {1, 81.15, 1813}, 0.0188);
  const std::vector<double> w = {10.0};
  const auto bode = BodeResponse(g, w);
  EXPECT_NEAR(bode.magnitude[0], 1778.0 / std::hypot(1713.0, 811.5), 1e-12);
  EXPECT_NEAR(bode.phase_deg[0], (-std::atan2(811.5, 1713.0) - 0.188) * 180.0 / kPi, 1e-10);
}

TEST(BodeResponse, PhaseOfLongDelayIsContinuousPastMinus180Degrees) {
  // theta = 0.1 s: at w = 100 the delay alone contributes -10 rad = -573 degrees. A
  // wrapped phase would lie in (-180, 180].
  const TransferFunction g({1.0}, {0.5, 1.0}, 0.1);
  const std::vector<double> w = LogSpace(0.1, 100.0, 50);
  const Bode bode = BodeResponse(g, w);
  const double expected = (-std::atan(50.0) - 10.0) * 180.0 / kPi;
  EXPECT_NEAR(bode.phase_deg.back(), expected, 1e-9);
  for (std::size_t k = 1; k < w.size(); ++k) EXPECT_LT(bode.phase_deg[k], bode.phase_deg[k - 1]);
}

TEST(BodeResponse, UnwrapsThirdOrderPhaseBeyondMinus180Degrees) {
  // 1/(s + 1)^3: arg = -3 atan(w), so -270 degrees as w -> infinity.
  const TransferFunction g({1.0}, {1.0, 3.0, 3.0, 1.0});
  const std::vector<double> w = LogSpace(0.01, 1000.0, 200);
  const Bode bode = BodeResponse(g, w);
  EXPECT_NEAR(bode.phase_deg.back(), -3.0 * std::atan(1000.0) * 180.0 / kPi, 1e-9);
}

TEST(BodeResponse, RejectsDecreasingGrid) {
  const TransferFunction g({1.0}, {1.0, 1.0});
  const std::vector<double> w = {1.0, 0.5};
  EXPECT_THAT([&] { BodeResponse(g, w); },
              ThrowsMessage<InvalidInput>(HasSubstr("not increasing at index 1")));
}

TEST(BodeResponse, SampledPlantMatchesTheModifiedZTransformWithContinuousPhase) {
  // K e^(-theta s)/(tau s + 1), K = 2, tau = 0.05, theta = 0.034 = 3 Ts + 4 ms, Ts = 10 ms.
  // Its ZOH equivalent by the modified z-transform, with a = e^(-Ts/tau):
  //   G(z) = K z^-4 [(1 - e^(-(Ts - eps)/tau)) + (e^(-(Ts - eps)/tau) - a) z^-1] / (1 - a z^-1)
  // and, both bracketed factors having positive coefficients, the continuous phase
  //   -4 w Ts + arg(b0 + b1 e^(-j w Ts)) - arg(1 - a e^(-j w Ts)).
  constexpr double kK = 2.0, kTau = 0.05, kTs = 0.01, kEps = 0.004;
  const SampledPlant plant(TransferFunction({kK}, {kTau, 1.0}, 0.034), kTs);
  const double a = std::exp(-kTs / kTau), c = std::exp(-(kTs - kEps) / kTau);
  const double b0 = kK * (1.0 - c), b1 = kK * (c - a);
  const std::vector<double> w = LogSpace(0.1, kPi / kTs, 50);
  const Bode bode = BodeResponse(plant, w);
  for (std::size_t i = 0; i < w.size(); ++i) {
    const std::complex<double> q = std::polar(1.0, -w[i] * kTs);
    const std::complex<double> numerator = b0 + b1 * q, denominator = 1.0 - a * q;
    EXPECT_NEAR(bode.magnitude[i], std::abs(numerator / denominator), 1e-9) << w[i];
    const double phase = -4.0 * w[i] * kTs + std::arg(numerator) - std::arg(denominator);
    EXPECT_NEAR(bode.phase_deg[i], phase * 180.0 / kPi, 1e-7) << w[i];
  }
  // Unwrapped to -4 x 180 at Nyquist, where both factors are real and positive.
  EXPECT_NEAR(bode.phase_deg.back(), -720.0, 1e-7);
}

TEST(BodeResponse, SampledPlantRejectsFrequenciesAboveNyquist) {
  const SampledPlant plant(TransferFunction({1.0}, {1.0, 1.0}), 0.01);
  const std::vector<double> w = {1.0, 400.0};
  EXPECT_THAT([&] { BodeResponse(plant, w); },
              ThrowsMessage<InvalidInput>(HasSubstr("above the Nyquist frequency")));
}

TEST(LogSpace, SpansDecadesEvenlyAndHitsEndpointsExactly) {
  const std::vector<double> w = LogSpace(0.1, 1000.0, 5);
  ASSERT_EQ(w.size(), 5u);
  EXPECT_EQ(w.front(), 0.1);
  EXPECT_EQ(w.back(), 1000.0);
  EXPECT_NEAR(w[2], 10.0, 1e-12);
}

TEST(LogSpace, RejectsNonPositiveStart) {
  EXPECT_THAT([] { LogSpace(0.0, 1.0, 10); }, ThrowsMessage<InvalidInput>(HasSubstr("0 < first")));
}

}  // namespace
}  // namespace identune::analysis
