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

#include "identune/analysis/discretization.h"
#include "identune/analysis/error.h"
#include "identune/analysis/simulation.h"
#include "identune/ident/excitation.h"
#include "white_noise.h"

namespace identune::ident {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kPi = std::numbers::pi;
constexpr double kDegPerRad = 180.0 / std::numbers::pi;

using testing::WhiteNoise;

double Db(std::complex<double> g) { return 20.0 * std::log10(std::abs(g)); }

// The difference of two phases [deg] on the branch nearest 0.
double PhaseError(double estimate_deg, std::complex<double> exact) {
  return std::remainder(estimate_deg - std::arg(exact) * kDegPerRad, 360.0);
}

// The plant's sampled (ZOH) response at w: what Welch's estimate converges to for an input
// held between samples.
std::complex<double> Sampled(const analysis::SampledPlant& plant, double w) {
  return plant.Evaluate(std::polar(1.0, w * plant.Ts()));
}

// A recording of g under `u` (exact ZOH simulation from rest) with seeded output noise.
std::vector<double> Respond(const analysis::TransferFunction& g, double Ts,
                            const std::vector<double>& u, double noise_sd, std::uint64_t seed) {
  std::vector<double> y = analysis::Simulate(analysis::SampledPlant(g, Ts), u);
  AddGaussianNoise(y, noise_sd, seed);
  return y;
}

const analysis::TransferFunction kPaperPlant({1778.0}, {1.0, 81.15, 1813.0}, 0.0188);  // Eq. 19

// What the estimate is held to at reliable, well-explained bins (coherence >= 0.9):
// 1.5 dB and 15 degrees. Derivation: with g2 = 0.9 and the fewest averages the rule allows
// (15 segments, n_d = 13.9), the 95 % radius is r = sqrt((20^(1/12.9) - 1) / 9) = 0.18,
// i.e. +1.4/-1.7 dB and 10.4 degrees; the segments of 8 response lengths keep the leakage
// bias an order below that. The magnitude tolerance is the mean of the two sides.
constexpr double kToleranceDb = 1.5;
constexpr double kToleranceDeg = 15.0;

struct Agreement {
  int well_explained = 0;  // bins with coherence >= 0.9 in the band considered
  int outside_tolerance = 0;
  int reliable = 0;
  int exact_inside_band = 0;  // reliable bins whose band contains the exact response
};

Agreement Compare(const EmpiricalFrequencyResponse& g, const analysis::SampledPlant& plant,
                  double w_low, double w_high) {
  Agreement a;
  for (std::size_t i = 0; i < g.frequency_rad_per_s.size(); ++i) {
    const double w = g.frequency_rad_per_s[i];
    const std::complex<double> exact = Sampled(plant, w);
    if (g.reliable[i] != 0) {
      ++a.reliable;
      if (std::abs(g.response[i] - exact) <= g.relative_radius[i] * std::abs(g.response[i])) {
        ++a.exact_inside_band;
      }
    }
    if (w < w_low || w > w_high || g.coherence[i] < 0.9) continue;
    ++a.well_explained;
    const double error_db = g.magnitude_db[i] - Db(exact);
    const double error_deg = PhaseError(g.phase_deg[i], exact);
    if (std::abs(error_db) > kToleranceDb || std::abs(error_deg) > kToleranceDeg) {
      ++a.outside_tolerance;
      ADD_FAILURE() << "w " << w << ": " << error_db << " dB, " << error_deg << " deg, g2 "
                    << g.coherence[i];
    }
  }
  return a;
}

struct PaperCase {
  const char* input;
  double duration_s;
  double hold_s;
  int min_well_explained;   // bins with g2 >= 0.9 between 1 and 200 rad/s
  double min_inside_share;  // of the reliable bins, those whose band holds the exact response
};

class PaperPlantRecording : public ::testing::TestWithParam<PaperCase> {};

TEST_P(PaperPlantRecording, EstimateIsWithinToleranceWhereCoherenceIsHigh) {
  const PaperCase c = GetParam();
  ExcitationOptions excitation;
  excitation.Ts = 0.001;
  excitation.duration_s = c.duration_s;
  excitation.hold_s = c.hold_s;
  excitation.seed = 7;
  const std::vector<double> u =
      std::string(c.input) == "prbs" ? Prbs(excitation) : MultiLevelSteps(excitation);
  const std::vector<double> y = Respond(kPaperPlant, 0.001, u, 0.02, 8);
  SpectralOptions options;
  options.response_length_s = ResponseLengthS(kPaperPlant);
  const EmpiricalFrequencyResponse g = EstimateFrequencyResponse(u, y, 0.001, options);
  EXPECT_FALSE(g.segment_limited);
  EXPECT_GE(g.segments, 15);
  const Agreement a = Compare(g, analysis::SampledPlant(kPaperPlant, 0.001), 1.0, 200.0);
  EXPECT_GE(a.well_explained, c.min_well_explained);
  EXPECT_EQ(a.outside_tolerance, 0);
  // The band is honest: at a 95 % level it holds the exact response at most reliable bins:
  // at least 85 % (a binomial 95 % over a few hundred bins, less the leakage error), or 60 %
  // for steps on the shortest segments (10^4 samples: L = 1024 = 8.7 response lengths, 18
  // segments), where leakage is of the order of the band (see the header).
  ASSERT_GT(a.reliable, 20);
  EXPECT_GE(a.exact_inside_band, c.min_inside_share * a.reliable)
      << a.exact_inside_band << " of " << a.reliable;
}

// 10^4 and 10^5 samples; the PRBS of the issue (20 ms bits), the steps of the shipped data.
INSTANTIATE_TEST_SUITE_P(PrbsAndSteps, PaperPlantRecording,
                         ::testing::Values(PaperCase{"prbs", 10.0, 0.02, 8, 0.85},
                                           PaperCase{"prbs", 100.0, 0.02, 25, 0.85},
                                           PaperCase{"steps", 10.0, 0.2, 4, 0.6},
                                           PaperCase{"steps", 100.0, 0.2, 10, 0.85}),
                         [](const auto& info) {
                           return std::string(info.param.input) +
                                  (info.param.duration_s > 50 ? "1e5" : "1e4");
                         });

TEST(EstimateFrequencyResponse, ResolvesALightlyDampedResonanceWithinTwoDb) {
  // zeta 0.05, wn 20 rad/s: a 20 dB peak of half-power width 2 rad/s, ringing for 4 s.
  constexpr double kWn = 20.0, kZeta = 0.05, kTs = 0.01;
  const analysis::TransferFunction g({kWn * kWn}, {1.0, 2.0 * kZeta * kWn, kWn * kWn});
  ExcitationOptions excitation;
  excitation.Ts = kTs;
  excitation.duration_s = 1000.0;
  excitation.hold_s = 0.02;
  excitation.low = -1.0;
  excitation.high = 1.0;
  const std::vector<double> u = Prbs(excitation);
  const std::vector<double> y = Respond(g, kTs, u, 0.05, 3);
  SpectralOptions options;
  options.response_length_s = ResponseLengthS(g);  // 4 s: L = 4096 bins of 0.15 rad/s
  const EmpiricalFrequencyResponse estimate = EstimateFrequencyResponse(u, y, kTs, options);
  EXPECT_EQ(estimate.segment_samples, 4096);
  const analysis::SampledPlant plant(g, kTs);
  double peak_estimate = -1e9, peak_exact = -1e9, w_peak = 0.0;
  for (std::size_t i = 0; i < estimate.frequency_rad_per_s.size(); ++i) {
    const double w = estimate.frequency_rad_per_s[i];
    if (w < 10.0 || w > 30.0) continue;
    ASSERT_TRUE(estimate.reliable[i]) << w;
    if (estimate.magnitude_db[i] > peak_estimate) {
      peak_estimate = estimate.magnitude_db[i];
      w_peak = w;
    }
    peak_exact = std::max(peak_exact, Db(Sampled(plant, w)));
  }
  EXPECT_NEAR(peak_exact, 20.0, 0.5);  // 1/(2 zeta) at the bins near wn
  EXPECT_NEAR(peak_estimate, peak_exact, 2.0);
  EXPECT_NEAR(w_peak, kWn * std::sqrt(1.0 - 2.0 * kZeta * kZeta), 0.5);
  const Agreement a = Compare(estimate, plant, 1.0, 100.0);
  EXPECT_GE(a.well_explained, 100);
  EXPECT_EQ(a.outside_tolerance, 0);
}

// A pure deadtime of a whole and of a fractional number of samples. Held input: a delay
// of 3.4 samples gives y[k] = u[k - 4] at the sample instants.
class PureDeadtime : public ::testing::TestWithParam<double> {};

TEST_P(PureDeadtime, GivesUnitGainAndAPhaseFallingContinuouslyToTheNyquistFrequency) {
  constexpr double kTs = 0.001;
  const double delay_samples = GetParam();
  const analysis::TransferFunction g({2.0}, {1.0}, delay_samples * kTs);
  const std::vector<double> u = WhiteNoise(20'000, 11);
  const std::vector<double> y = Respond(g, kTs, u, 0.2, 12);
  const EmpiricalFrequencyResponse estimate = EstimateFrequencyResponse(u, y, kTs);
  const double whole = std::ceil(delay_samples);
  int reliable = 0;
  for (std::size_t i = 0; i < estimate.frequency_rad_per_s.size(); ++i) {
    const double w = estimate.frequency_rad_per_s[i];
    ASSERT_TRUE(estimate.reliable[i]) << w;
    ++reliable;
    EXPECT_NEAR(estimate.magnitude_db[i], Db(2.0), 0.5) << w;
    // Unwrapped: the same branch as -whole w Ts, down to -whole * 180 at Nyquist.
    EXPECT_NEAR(estimate.phase_deg[i], -whole * w * kTs * kDegPerRad, 5.0) << w;
  }
  EXPECT_EQ(reliable, estimate.segment_samples / 2);
  EXPECT_EQ(estimate.frequency_rad_per_s.back(), kPi / kTs);
}

INSTANTIATE_TEST_SUITE_P(WholeAndFractional, PureDeadtime, ::testing::Values(3.0, 3.4));

TEST(EstimateFrequencyResponse, IsExactForANoiseFreeFastSystem) {
  // y[k] = 0.5 y[k-1] + 0.5 u[k-1]: an impulse response of a few samples, far shorter than
  // the segments, so leakage is the only error and it is below 0.1 dB.
  const std::vector<double> u = WhiteNoise(20'000, 11);
  std::vector<double> y(u.size(), 0.0);
  for (std::size_t k = 1; k < u.size(); ++k) y[k] = 0.5 * y[k - 1] + 0.5 * u[k - 1];
  const EmpiricalFrequencyResponse g = EstimateFrequencyResponse(u, y, 0.01);
  EXPECT_EQ(g.segment_samples, 1024);  // the largest power of two <= N/16
  for (std::size_t i = 0; i < g.frequency_rad_per_s.size(); ++i) {
    const std::complex<double> z = std::polar(1.0, -g.frequency_rad_per_s[i] * 0.01);
    const std::complex<double> exact = 0.5 * z / (1.0 - 0.5 * z);
    EXPECT_NEAR(g.magnitude_db[i], Db(exact), 0.1);
    EXPECT_NEAR(PhaseError(g.phase_deg[i], exact), 0.0, 0.5);
    EXPECT_GT(g.coherence[i], 0.99);
  }
}

TEST(EstimateFrequencyResponse, BandHoldsTheExactResponseAtItsConfidenceLevel) {
  // Output noise as strong as the response (g2 about 0.5): over 512 bins of one record,
  // the share of bins whose 95 % band holds the exact response is binomial around 0.95
  // (standard deviation 1 %); 0.91..0.99 fails a band too narrow or too wide by ~25 %.
  const std::vector<double> u = WhiteNoise(65'536, 21);
  std::vector<double> y(u.size(), 0.0);
  for (std::size_t k = 1; k < u.size(); ++k) y[k] = 0.5 * y[k - 1] + 0.5 * u[k - 1];
  const std::vector<double> noise = WhiteNoise(u.size(), 22, 0.58);
  for (std::size_t k = 0; k < y.size(); ++k) y[k] += noise[k];
  SpectralOptions options;
  options.segment_samples = 1024;
  const EmpiricalFrequencyResponse g = EstimateFrequencyResponse(u, y, 0.01, options);
  EXPECT_EQ(g.segments, 127);  // (65536 - 1024) / 512 + 1
  EXPECT_NEAR(g.effective_averages, 127.0 * 127.0 / (127.0 + 2.0 / 9.0 * 126.0), 1e-9);
  int inside = 0;
  for (std::size_t i = 0; i < g.frequency_rad_per_s.size(); ++i) {
    const std::complex<double> z = std::polar(1.0, -g.frequency_rad_per_s[i] * 0.01);
    const std::complex<double> exact = 0.5 * z / (1.0 - 0.5 * z);
    if (std::abs(g.response[i] - exact) <= g.relative_radius[i] * std::abs(g.response[i])) {
      ++inside;
    }
  }
  const double share = static_cast<double>(inside) / static_cast<double>(g.response.size());
  EXPECT_GT(share, 0.91);
  EXPECT_LT(share, 0.99);
}

TEST(EstimateFrequencyResponse, MarksBinsWithoutInputPowerOrCoherenceAsUnreliable) {
  // A PRBS of 10-sample bits has spectral nulls at multiples of a tenth of the sampling
  // rate: bins there carry no input power, so only noise is left and they are unreliable.
  ExcitationOptions excitation;
  excitation.Ts = 0.001;
  excitation.duration_s = 20.0;
  excitation.hold_s = 0.01;
  const std::vector<double> u = Prbs(excitation);
  const std::vector<double> y = Respond(kPaperPlant, 0.001, u, 0.02, 4);
  SpectralOptions options;
  options.segment_samples = 1000;  // bins at multiples of 1 Hz: the nulls fall on bins
  const EmpiricalFrequencyResponse g = EstimateFrequencyResponse(u, y, 0.001, options);
  for (std::size_t i = 0; i < g.frequency_rad_per_s.size(); ++i) {
    const double hz = g.frequency_rad_per_s[i] / (2.0 * kPi);
    if (std::abs(std::remainder(hz, 100.0)) < 1e-6) {
      EXPECT_FALSE(g.reliable[i]) << hz << " Hz";
      EXPECT_LT(g.coherence[i], 0.5) << hz << " Hz";
    }
    if (g.reliable[i] == 0) continue;
    EXPECT_LE(g.relative_radius[i], 0.5);
    EXPECT_LT(g.magnitude_db_low[i], g.magnitude_db[i]);
    EXPECT_GT(g.magnitude_db_high[i], g.magnitude_db[i]);
    EXPECT_NEAR(g.phase_deg_high[i] - g.phase_deg[i], std::asin(g.relative_radius[i]) * kDegPerRad,
                1e-9);
  }
}

TEST(EstimateFrequencyResponse, RemovesSegmentMeansSoOffsetsDoNotChangeTheEstimate) {
  const std::vector<double> u = WhiteNoise(4096, 5);
  std::vector<double> y(u.size(), 0.0), u_shifted = u, y_shifted;
  for (std::size_t k = 1; k < u.size(); ++k) y[k] = 0.8 * y[k - 1] + u[k - 1];
  y_shifted = y;
  for (double& v : u_shifted) v += 3.0;
  for (double& v : y_shifted) v -= 40.0;
  const EmpiricalFrequencyResponse a = EstimateFrequencyResponse(u, y, 0.01);
  const EmpiricalFrequencyResponse b = EstimateFrequencyResponse(u_shifted, y_shifted, 0.01);
  for (std::size_t i = 0; i < a.response.size(); ++i) {
    EXPECT_NEAR(std::abs(a.response[i] - b.response[i]), 0.0, 1e-9 * std::abs(a.response[i]));
  }
}

TEST(EstimateFrequencyResponse, PoolsTheSegmentsOfSeveralRecords) {
  const std::vector<double> u = WhiteNoise(8192, 5), v = WhiteNoise(3000, 6);
  std::vector<double> y(u.size(), 0.0), z(v.size(), 0.0);
  for (std::size_t k = 1; k < u.size(); ++k) y[k] = 0.8 * y[k - 1] + u[k - 1];
  for (std::size_t k = 1; k < v.size(); ++k) z[k] = 0.8 * z[k - 1] + v[k - 1] + 7.0;
  SpectralOptions options;
  options.segment_samples = 512;
  const std::vector<SpectralRecord> records = {{u, y}, {v, z}};
  const EmpiricalFrequencyResponse g = EstimateFrequencyResponse(records, 0.01, options);
  EXPECT_EQ(g.segments, 31 + 10);  // (8192 - 512)/256 + 1 and (3000 - 512)/256 + 1
  EXPECT_NEAR(g.effective_averages, 41.0 * 41.0 / (41.0 + 2.0 / 9.0 * (30 + 9)), 1e-9);
  for (std::size_t i = 0; i < g.response.size(); ++i) {
    const std::complex<double> q = std::polar(1.0, -g.frequency_rad_per_s[i] * 0.01);
    EXPECT_NEAR(std::abs(g.response[i] / (q / (1.0 - 0.8 * q)) - 1.0), 0.0, 0.05);
  }
}

TEST(EstimateFrequencyResponse, KeepsLogSpacedBinsFromTheFirstToTheNyquistFrequency) {
  const std::vector<double> u = WhiteNoise(100'000, 5);
  const std::vector<double> y = u;
  SpectralOptions options;
  options.points = 120;
  const EmpiricalFrequencyResponse g = EstimateFrequencyResponse(u, y, 0.001, options);
  EXPECT_EQ(g.segment_samples, 4096);
  ASSERT_LE(g.frequency_rad_per_s.size(), 120u);
  EXPECT_GT(g.frequency_rad_per_s.size(), 90u);
  EXPECT_DOUBLE_EQ(g.frequency_rad_per_s.front(), g.resolution_rad_per_s);
  EXPECT_DOUBLE_EQ(g.frequency_rad_per_s.back(), kPi / 0.001);
  for (std::size_t i = 1; i < g.frequency_rad_per_s.size(); ++i) {
    EXPECT_GT(g.frequency_rad_per_s[i], g.frequency_rad_per_s[i - 1]);
  }
}

TEST(EstimateFrequencyResponse, ChoosesSegmentsOfEightResponseLengthsWithinTheRecord) {
  const std::vector<double> u = WhiteNoise(100'000, 5);
  SpectralOptions options;
  options.response_length_s = 0.12;  // 8 R = 960 samples, but N/32 = 3125: L = 4096
  EXPECT_EQ(EstimateFrequencyResponse(u, u, 0.001, options).segment_samples, 4096);
  options.response_length_s = 1.0;  // 8 R = 8000: L = 8192 (N/8 = 12500 allows it)
  EXPECT_EQ(EstimateFrequencyResponse(u, u, 0.001, options).segment_samples, 8192);
  EXPECT_FALSE(EstimateFrequencyResponse(u, u, 0.001, options).segment_limited);
  options.response_length_s = 3.0;  // 8 R = 24000 > N/8: the longest allowed, and said so
  const EmpiricalFrequencyResponse g = EstimateFrequencyResponse(u, u, 0.001, options);
  EXPECT_EQ(g.segment_samples, 8192);
  EXPECT_TRUE(g.segment_limited);
  options.response_length_s = std::numeric_limits<double>::infinity();  // an integrator
  EXPECT_EQ(EstimateFrequencyResponse(u, u, 0.001, options).segment_samples, 8192);
}

TEST(CompareWithEstimate, TellsTheTruePlantFromAModelWithoutItsDeadtime) {
  ExcitationOptions excitation;
  excitation.duration_s = 100.0;
  excitation.hold_s = 0.02;
  const std::vector<double> u = Prbs(excitation);
  const std::vector<double> y = Respond(kPaperPlant, 0.001, u, 0.02, 8);
  SpectralOptions options;
  options.response_length_s = ResponseLengthS(kPaperPlant);
  const EmpiricalFrequencyResponse g = EstimateFrequencyResponse(u, y, 0.001, options);
  const EstimateAgreement truth =
      CompareWithEstimate(g, analysis::SampledPlant(kPaperPlant, 0.001));
  // The same static gain and a similar bandwidth, but no deadtime.
  const analysis::TransferFunction wrong({0.98}, {0.03, 1.0});
  const EstimateAgreement other = CompareWithEstimate(g, analysis::SampledPlant(wrong, 0.001));
  int reliable = 0;
  for (const std::uint8_t r : g.reliable) reliable += r;
  EXPECT_EQ(truth.reliable_bins, reliable);
  EXPECT_GE(truth.inside_band, 0.85 * reliable);
  EXPECT_LT(truth.rms_error_db, 1.0);
  EXPECT_LT(truth.rms_error_deg, 5.0);
  EXPECT_LE(other.inside_band, 0.1 * reliable);
  EXPECT_GT(other.rms_error_deg, 30.0) << other.rms_error_db << " dB, " << other.inside_band;
}

TEST(ResponseLengthS, IsTheDeadtimePlusFourTimeConstantsOfTheSlowestPole) {
  EXPECT_DOUBLE_EQ(ResponseLengthS(analysis::TransferFunction({1.0}, {2.0, 1.0}, 0.5)), 8.5);
  // Eq. 19: poles -40.575 +- 10.96 j, so 4 / 40.575 + 0.0188.
  EXPECT_NEAR(ResponseLengthS(kPaperPlant), 0.0188 + 4.0 / 40.575, 1e-9);
  // An integrator does not count: 1/(s (0.5 s + 1)) e^(-0.1 s) takes its lag's 4 * 0.5 s.
  EXPECT_DOUBLE_EQ(ResponseLengthS(analysis::TransferFunction({1.0}, {0.5, 1.0, 0.0}, 0.1)), 2.1);
  // An unstable pole never settles.
  EXPECT_TRUE(std::isinf(ResponseLengthS(analysis::TransferFunction({1.0}, {1.0, -1.0}))));
  EXPECT_DOUBLE_EQ(ResponseLengthS(analysis::TransferFunction({3.0}, {1.0}, 0.2)), 0.2);
}

TEST(EstimateFrequencyResponse, RejectsConstantInputOrOutput) {
  const std::vector<double> constant(400, 2.0), moving = WhiteNoise(400, 1);
  EXPECT_THAT([&] { EstimateFrequencyResponse(constant, moving, 0.01); },
              ThrowsMessage<InvalidInput>(HasSubstr("the input is constant")));
  EXPECT_THAT([&] { EstimateFrequencyResponse(moving, constant, 0.01); },
              ThrowsMessage<InvalidInput>(HasSubstr("the output is constant")));
}

TEST(EstimateFrequencyResponse, RejectsRecordsOfDifferentLengthOrNonFiniteSamples) {
  const std::vector<double> u = WhiteNoise(300, 1), y = WhiteNoise(301, 2);
  EXPECT_THAT([&] { EstimateFrequencyResponse(u, y, 0.01); },
              ThrowsMessage<InvalidInput>(HasSubstr("300 input and 301 output samples")));
  std::vector<double> bad = u;
  bad[7] = std::numeric_limits<double>::infinity();
  EXPECT_THAT([&] { EstimateFrequencyResponse(u, bad, 0.01); },
              ThrowsMessage<InvalidInput>(HasSubstr("output[7] = inf is not a finite number")));
}

TEST(EstimateFrequencyResponse, RejectsRecordsTooShortForTwoSegments) {
  const std::vector<double> u = WhiteNoise(255, 1);
  EXPECT_THAT([&] { EstimateFrequencyResponse(u, u, 0.01); },
              ThrowsMessage<InvalidInput>(HasSubstr("at least 256 samples")));
  const std::vector<double> v = WhiteNoise(1000, 1);
  SpectralOptions options;
  options.segment_samples = 600;
  EXPECT_THAT([&] { EstimateFrequencyResponse(v, v, 0.01, options); },
              ThrowsMessage<InvalidInput>(HasSubstr("segment length L = 600")));
}

TEST(EstimateFrequencyResponse, RejectsNonPositiveSampleTime) {
  const std::vector<double> u = WhiteNoise(400, 1);
  EXPECT_THAT([&] { EstimateFrequencyResponse(u, u, 0.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("Ts must be finite and > 0, got 0")));
}

TEST(SpectralOptions, NamesTheFieldThatBreaksItsRule) {
  std::string why;
  EXPECT_TRUE(SpectralOptions{}.IsValid(&why));
  SpectralOptions options;
  options.segment_samples = 8;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("segment_samples must be 0 (the rule) or >= 16, got 8"));
  options = {};
  options.confidence = 1.0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("confidence"));
  options = {};
  options.response_length_s = -1.0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("response_length_s"));
  options = {};
  options.points = -2;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("points"));
  options = {};
  options.max_relative_radius = 0.0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("max_relative_radius"));
}

}  // namespace
}  // namespace identune::ident
