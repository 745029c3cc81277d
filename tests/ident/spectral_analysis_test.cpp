#include "identune/ident/spectral_analysis.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "identune/analysis/error.h"
#include "white_noise.h"

namespace identune::ident {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kPi = std::numbers::pi;
constexpr double kDegPerRad = 180.0 / std::numbers::pi;

using testing::WhiteNoise;

// The plant of the round trips: y[k] = a y[k-1] + b u[k-1], a = b = 0.5 (static gain 1,
// impulse response h[j] = 0.5^j, j >= 1, time constant about 1.4 samples << M = 30).
constexpr double kA = 0.5, kB = 0.5, kTs = 0.01;

std::vector<double> FirstOrder(const std::vector<double>& u) {
  std::vector<double> y(u.size(), 0.0);
  for (std::size_t k = 1; k < u.size(); ++k) y[k] = kA * y[k - 1] + kB * u[k - 1];
  return y;
}

// G(e^{i theta}) = b e^{-i theta} / (1 - a e^{-i theta}) and its continuous phase
// -theta - atan2(a sin theta, 1 - a cos theta) (in (-pi, 0] on 0 <= theta <= pi).
std::complex<double> FirstOrderResponse(double theta) {
  const std::complex<double> z = std::polar(1.0, -theta);
  return kB * z / (1.0 - kA * z);
}
double FirstOrderPhaseDeg(double theta) {
  return (-theta - std::atan2(kA * std::sin(theta), 1.0 - kA * std::cos(theta))) * kDegPerRad;
}

// Normalised frequencies theta = w Ts [rad/sample] from near 0 to Nyquist.
const std::vector<double> kThetas = {0.01, 0.1, 0.5, 1.0, 2.0, kPi};

std::vector<double> Frequencies(const std::vector<double>& thetas) {
  std::vector<double> w;
  for (const double theta : thetas) w.push_back(theta / kTs);
  return w;
}

TEST(EstimateFrequencyResponse, MatchesFirstOrderDiscreteSystemFromWhiteNoise) {
  // Tolerance 3 % in magnitude, 2 degrees in phase. Bias: in expectation the window
  // multiplies h[j] by W(j) = 0.5 (1 + cos(pi j / 30)); sum_j W(j) h[j] e^{-i theta j},
  // summed independently in Python, lowers |G| by 1.6 % at theta -> 0, 0.6 % at 0.5 and
  // < 0.1 % above 1, and moves the phase by at most 0.5 degree. Variance: without output
  // noise the only random part is the leakage of the input's covariances R_u(j), j != 0
  // (standard deviation 1/sqrt(N) = 0.7 %), which largely cancels in Phi_yu / Phi_u; it was
  // below 0.1 % and 0.2 degree beyond the bias for this seed.
  const std::vector<double> u = WhiteNoise(20'000, 11);
  const std::vector<double> y = FirstOrder(u);
  const EmpiricalFrequencyResponse g = EstimateFrequencyResponse(u, y, kTs, Frequencies(kThetas));
  EXPECT_EQ(g.lag_window, 30);  // min(floor(20000 / 10), 30)
  ASSERT_EQ(g.response.size(), kThetas.size());
  for (std::size_t i = 0; i < kThetas.size(); ++i) {
    const std::complex<double> exact = FirstOrderResponse(kThetas[i]);
    EXPECT_NEAR(std::abs(g.response[i]) / std::abs(exact), 1.0, 0.03) << "theta " << kThetas[i];
    EXPECT_NEAR(g.phase_deg[i], FirstOrderPhaseDeg(kThetas[i]), 2.0) << "theta " << kThetas[i];
    EXPECT_NEAR(g.magnitude_db[i], 20.0 * std::log10(std::abs(g.response[i])), 1e-12);
    EXPECT_EQ(g.frequency_rad_per_s[i], kThetas[i] / kTs);
  }
}

TEST(EstimateFrequencyResponse, CoherenceIsNearOneForNoiseFreeData) {
  // Below 1 only through the window's smoothing of a G that varies across the band.
  const std::vector<double> u = WhiteNoise(20'000, 12);
  const EmpiricalFrequencyResponse g =
      EstimateFrequencyResponse(u, FirstOrder(u), kTs, Frequencies(kThetas));
  for (std::size_t i = 0; i < kThetas.size(); ++i) {
    EXPECT_GT(g.coherence[i], 0.97) << "theta " << kThetas[i];
    EXPECT_LE(g.coherence[i], 1.0);
  }
}

TEST(EstimateFrequencyResponse, CoherenceFallsToTheoryWithEqualPowerOutputNoise) {
  // White output noise v with the variance of the noise-free output, sum h^2 = 1/3:
  // coherence = |G|^2 / (|G|^2 + 1/3), from 0.75 at theta -> 0 to 0.25 at Nyquist. The
  // estimate averages about 2.7 N / M = 1800 degrees of freedom: standard deviation
  // below 0.02, tolerance 0.06.
  const std::size_t n = 20'000;
  const std::vector<double> u = WhiteNoise(n, 13);
  std::vector<double> y = FirstOrder(u);
  const std::vector<double> v = WhiteNoise(n, 14, std::sqrt(1.0 / 3.0));
  for (std::size_t k = 0; k < n; ++k) y[k] += v[k];
  const EmpiricalFrequencyResponse g = EstimateFrequencyResponse(u, y, kTs, Frequencies(kThetas));
  for (std::size_t i = 0; i < kThetas.size(); ++i) {
    const double gain2 = std::norm(FirstOrderResponse(kThetas[i]));
    EXPECT_NEAR(g.coherence[i], gain2 / (gain2 + 1.0 / 3.0), 0.06) << "theta " << kThetas[i];
    EXPECT_LT(g.coherence[i], 0.8);
    if (kThetas[i] >= 1.0) {
      EXPECT_LT(g.coherence[i], 0.6) << "theta " << kThetas[i];
    }
  }
}

TEST(EstimateFrequencyResponse, PhaseOfThreeSampleDelayIsContinuousPastMinus180Degrees) {
  // y[k] = u[k-3]: phase -3 theta down to -540 degrees at Nyquist, magnitude W(3) =
  // 0.5 (1 + cos(pi/10)) = 0.97553 (the window's bias, exact in expectation). Random part:
  // R_u(j), j != 0, of standard deviation 1/sqrt(N), enters weighted by W(j+3) - W(3) W(j)
  // ~ 0.16 sin(pi j / M), about 0.6 % relative or 0.35 degree rms; tolerances 2 degrees
  // and 2 % (the largest phase error over the 60 frequencies was 1 degree).
  const std::size_t n = 20'000;
  const std::vector<double> u = WhiteNoise(n, 15);
  std::vector<double> y(n, 0.0);
  for (std::size_t k = 3; k < n; ++k) y[k] = u[k - 3];
  std::vector<double> thetas;
  for (int i = 1; i <= 60; ++i) thetas.push_back(i * kPi / 60.0);
  const EmpiricalFrequencyResponse g = EstimateFrequencyResponse(u, y, kTs, Frequencies(thetas));
  for (std::size_t i = 0; i < thetas.size(); ++i) {
    EXPECT_NEAR(g.phase_deg[i], -3.0 * thetas[i] * kDegPerRad, 2.0) << "theta " << thetas[i];
    EXPECT_NEAR(std::abs(g.response[i]), 0.5 * (1.0 + std::cos(kPi / 10.0)), 0.02);
  }
  EXPECT_NEAR(g.phase_deg.back(), -540.0, 2.0);
}

TEST(EstimateFrequencyResponse, RemovesMeansSoOffsetsDoNotChangeTheEstimate) {
  const std::vector<double> u = WhiteNoise(5000, 16);
  const std::vector<double> y = FirstOrder(u);
  std::vector<double> u_offset = u, y_offset = y;
  for (double& v : u_offset) v += 5.0;
  for (double& v : y_offset) v -= 3.0;
  const auto w = Frequencies(kThetas);
  const EmpiricalFrequencyResponse plain = EstimateFrequencyResponse(u, y, kTs, w);
  const EmpiricalFrequencyResponse offset = EstimateFrequencyResponse(u_offset, y_offset, kTs, w);
  for (std::size_t i = 0; i < w.size(); ++i) {
    EXPECT_NEAR(std::abs(offset.response[i] - plain.response[i]), 0.0, 1e-9);
    EXPECT_NEAR(offset.coherence[i], plain.coherence[i], 1e-9);
  }
}

TEST(EstimateFrequencyResponse, UsesMatlabDefaultLagWindowOrTheGivenOne) {
  const std::vector<double> u = WhiteNoise(250, 17);
  const std::vector<double> y = FirstOrder(u);
  const std::vector<double> w = {1.0 / kTs};
  EXPECT_EQ(EstimateFrequencyResponse(u, y, kTs, w).lag_window, 25);  // floor(250 / 10)
  SpectralOptions options;
  options.lag_window = 124;  // the largest M below N/2 = 125
  EXPECT_EQ(EstimateFrequencyResponse(u, y, kTs, w, options).lag_window, 124);
}

TEST(EstimateFrequencyResponse, ReportsNanWhereTheWindowedInputSpectrumIsNotPositive) {
  // u = sin(0.3 k): Phi_u(w) is 1/4 of the spectral window centred on +-0.3 rad/sample,
  // whose first side lobe reaches -2.7 % of the peak at 0.3 + 2.36 pi/M = 0.547 (M = 30).
  const std::size_t n = 2000;
  std::vector<double> u(n), y(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) u[k] = std::sin(0.3 * static_cast<double>(k));
  for (std::size_t k = 1; k < n; ++k) y[k] = u[k - 1];
  const std::vector<double> w = {0.3, 0.547};
  const EmpiricalFrequencyResponse g = EstimateFrequencyResponse(u, y, 1.0, w);
  ASSERT_EQ(g.lag_window, 30);
  EXPECT_NEAR(std::abs(g.response[0]), 1.0, 0.05);  // at the line: the delay of 1 sample
  EXPECT_NEAR(g.phase_deg[0], -0.3 * kDegPerRad, 3.0);
  EXPECT_GT(g.coherence[0], 0.95);
  EXPECT_TRUE(std::isnan(g.response[1].real()));
  EXPECT_TRUE(std::isnan(g.magnitude_db[1]));
  EXPECT_TRUE(std::isnan(g.phase_deg[1]));
  EXPECT_EQ(g.coherence[1], 0.0);
}

TEST(EstimateFrequencyResponse, AcceptsNyquistFrequencyAndEmptyFrequencyList) {
  const std::vector<double> u = WhiteNoise(200, 18);
  const std::vector<double> y = FirstOrder(u);
  const std::vector<double> nyquist = {kPi / kTs};
  EXPECT_EQ(EstimateFrequencyResponse(u, y, kTs, nyquist).response.size(), 1u);
  EXPECT_TRUE(EstimateFrequencyResponse(u, y, kTs, {}).response.empty());
}

TEST(EstimateFrequencyResponse, RejectsFrequencyAboveNyquistOrNotPositive) {
  const std::vector<double> u = WhiteNoise(200, 19);
  const std::vector<double> y = FirstOrder(u);
  const std::vector<double> above = {1.0, 1.001 * kPi / kTs};
  EXPECT_THAT([&] { EstimateFrequencyResponse(u, y, kTs, above); },
              ThrowsMessage<InvalidInput>(HasSubstr("frequency[1] = 314.4")));
  EXPECT_THAT([&] { EstimateFrequencyResponse(u, y, kTs, above); },
              ThrowsMessage<InvalidInput>(HasSubstr("outside (0, pi/Ts = 314.159")));
  const std::vector<double> zero = {0.0};
  EXPECT_THAT([&] { EstimateFrequencyResponse(u, y, kTs, zero); },
              ThrowsMessage<InvalidInput>(HasSubstr("frequency[0] = 0 rad/s is outside")));
}

TEST(EstimateFrequencyResponse, RejectsConstantInputOrOutput) {
  const std::vector<double> constant(200, 2.0), noise = WhiteNoise(200, 20);
  const std::vector<double> w = {1.0};
  EXPECT_THAT([&] { EstimateFrequencyResponse(constant, noise, kTs, w); },
              ThrowsMessage<InvalidInput>(HasSubstr("the input is constant (2)")));
  EXPECT_THAT([&] { EstimateFrequencyResponse(noise, constant, kTs, w); },
              ThrowsMessage<InvalidInput>(HasSubstr("the output is constant (2)")));
}

TEST(EstimateFrequencyResponse, RejectsRecordsOfDifferentLengthOrNonFiniteSamples) {
  const std::vector<double> u = WhiteNoise(200, 21);
  std::vector<double> y = WhiteNoise(201, 22);
  const std::vector<double> w = {1.0};
  EXPECT_THAT([&] { EstimateFrequencyResponse(u, y, kTs, w); },
              ThrowsMessage<InvalidInput>(HasSubstr("200 input and 201 output samples")));
  y.pop_back();
  y[7] = std::numeric_limits<double>::infinity();
  EXPECT_THAT([&] { EstimateFrequencyResponse(u, y, kTs, w); },
              ThrowsMessage<InvalidInput>(HasSubstr("output[7] = inf is not a finite number")));
}

TEST(EstimateFrequencyResponse, RejectsLagWindowOutsideTwoToHalfTheRecord) {
  const std::vector<double> u = WhiteNoise(100, 23);
  const std::vector<double> y = FirstOrder(u);
  const std::vector<double> w = {1.0};
  SpectralOptions options;
  options.lag_window = 50;
  EXPECT_THAT([&] { EstimateFrequencyResponse(u, y, kTs, w, options); },
              ThrowsMessage<InvalidInput>(HasSubstr("lag window M = 50 must be below N/2 = 50")));
  options.lag_window = 1;
  EXPECT_THAT([&] { EstimateFrequencyResponse(u, y, kTs, w, options); },
              ThrowsMessage<InvalidInput>(HasSubstr("0 (default) or >= 2, got 1")));
}

TEST(EstimateFrequencyResponse, RejectsTooShortRecordForTheDefaultLagWindow) {
  const std::vector<double> u = WhiteNoise(19, 24);
  const std::vector<double> y = FirstOrder(u);
  const std::vector<double> w = {1.0};
  EXPECT_THAT([&] { EstimateFrequencyResponse(u, y, kTs, w); },
              ThrowsMessage<InvalidInput>(HasSubstr("at least 20 samples")));
  SpectralOptions options;
  options.lag_window = 4;  // an explicit M only needs N > 2 M
  EXPECT_NO_THROW(EstimateFrequencyResponse(u, y, kTs, w, options));
}

TEST(EstimateFrequencyResponse, RejectsNonPositiveSampleTime) {
  const std::vector<double> u = WhiteNoise(100, 25);
  const std::vector<double> y = FirstOrder(u);
  const std::vector<double> w = {1.0};
  EXPECT_THAT([&] { EstimateFrequencyResponse(u, y, 0.0, w); },
              ThrowsMessage<InvalidInput>(HasSubstr("Ts must be finite and > 0, got 0")));
}

TEST(SpectralOptions, AcceptsDefaultAndLagWindowsFromTwoOnly) {
  std::string why;
  EXPECT_TRUE(SpectralOptions{}.IsValid(&why));
  EXPECT_TRUE(SpectralOptions{.lag_window = 2}.IsValid(&why));
  EXPECT_FALSE(SpectralOptions{.lag_window = -3}.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("got -3"));
  EXPECT_FALSE(SpectralOptions{.lag_window = 1}.IsValid(nullptr));
}

}  // namespace
}  // namespace identune::ident
