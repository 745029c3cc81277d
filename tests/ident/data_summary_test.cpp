#include "identune/ident/data_summary.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "identune/analysis/error.h"
#include "identune/ident/io_data.h"

namespace identune::ident {
namespace {

using ::testing::AllOf;
using ::testing::Contains;
using ::testing::Each;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::Not;
using ::testing::Optional;
using ::testing::SizeIs;

// A uniform number in [-1, 1) from the raw 64-bit engine output, which the standard fixes
// (the distributions are implementation-defined).
double Uniform(std::mt19937_64& engine) {
  return 2.0 * static_cast<double>(engine() >> 11) * 0x1.0p-53 - 1.0;
}

struct Experiment {
  std::vector<double> u;
  std::vector<double> y;
};

// Simulates the exact ZOH discretisation of K / (tau s + 1),
//   y[k] = a y[k-1] + K (1 - a) u[k-1],  a = exp(-Ts / tau),
// from rest, driven by a random input that jumps to a new level every `hold` samples.
Experiment SimulateFirstOrder(double tau, double Ts, std::size_t n, std::size_t hold,
                              double K = 2.0, std::uint64_t seed = 7) {
  std::mt19937_64 engine(seed);
  Experiment e{std::vector<double>(n), std::vector<double>(n, 0.0)};
  for (std::size_t k = 0; k < n; ++k) e.u[k] = k % hold == 0 ? Uniform(engine) : e.u[k - 1];
  const double a = std::exp(-Ts / tau);
  for (std::size_t k = 1; k < n; ++k) e.y[k] = a * e.y[k - 1] + K * (1.0 - a) * e.u[k - 1];
  return e;
}

IoData ToIoData(Experiment e, double Ts) {
  return IoData::FromSamples(std::move(e.u), std::move(e.y), Ts, {.output_name = "speed"});
}

TEST(Summarize, ReportsSizeTimingAndStatistics) {
  // u = 0..9: mean 4.5, population variance (n^2 - 1) / 12 = 8.25.
  std::vector<double> u(10), y(10);
  for (std::size_t k = 0; k < 10; ++k) {
    u[k] = static_cast<double>(k);
    y[k] = k % 2 == 0 ? 1.0 : -1.0;
  }
  const DataSummary summary = Summarize(IoData::FromSamples(u, y, 0.5));
  EXPECT_EQ(summary.samples, 10U);
  EXPECT_DOUBLE_EQ(summary.Ts, 0.5);
  EXPECT_DOUBLE_EQ(summary.duration_s, 4.5);
  EXPECT_DOUBLE_EQ(summary.input.min, 0.0);
  EXPECT_DOUBLE_EQ(summary.input.max, 9.0);
  EXPECT_DOUBLE_EQ(summary.input.mean, 4.5);
  EXPECT_DOUBLE_EQ(summary.input.std, std::sqrt(8.25));
  EXPECT_DOUBLE_EQ(summary.output.min, -1.0);
  EXPECT_DOUBLE_EQ(summary.output.max, 1.0);
  EXPECT_DOUBLE_EQ(summary.output.mean, 0.0);
  EXPECT_DOUBLE_EQ(summary.output.std, 1.0);
}

TEST(Summarize, KeepsStandardDeviationAccurateForALargeOffset) {
  std::vector<double> y(100);
  for (std::size_t k = 0; k < y.size(); ++k) y[k] = 1e9 + (k % 2 == 0 ? 1.0 : -1.0);
  const DataSummary summary = Summarize(IoData::FromSamples(std::vector<double>(100, 0.0), y, 1.0));
  EXPECT_NEAR(summary.output.std, 1.0, 1e-6);
}

TEST(Summarize, EstimatesTheTimeConstantOfANoiseFreeFirstOrderSystem) {
  // tau / Ts = 50: no sampling warning. Noise-free data fits the ARX model exactly, so the
  // estimate is within 1e-6 relative (only rounding).
  const double tau = 0.05, Ts = 0.001;
  const DataSummary summary = Summarize(ToIoData(SimulateFirstOrder(tau, Ts, 5000, 200), Ts));
  ASSERT_TRUE(summary.time_constant_estimate_s.has_value());
  EXPECT_NEAR(*summary.time_constant_estimate_s, tau, 1e-6 * tau);
  EXPECT_THAT(summary.warnings, IsEmpty());
}

TEST(Summarize, EstimatesTheTimeConstantWithinFivePercentUnderMeasurementNoise) {
  // Output noise 0.5 % of the output's standard deviation; ARX bias stays well below 5 %.
  const double tau = 0.05, Ts = 0.001;
  Experiment e = SimulateFirstOrder(tau, Ts, 20000, 300);
  std::mt19937_64 engine(11);
  for (double& y : e.y) y += 0.005 * 0.8 * Uniform(engine);
  const DataSummary summary = Summarize(ToIoData(std::move(e), Ts));
  ASSERT_TRUE(summary.time_constant_estimate_s.has_value());
  EXPECT_NEAR(*summary.time_constant_estimate_s, tau, 0.05 * tau);
}

TEST(Summarize, WarnsWhenTheInputNeverChanges) {
  std::vector<double> y(50);
  for (std::size_t k = 0; k < y.size(); ++k) y[k] = std::sin(0.3 * static_cast<double>(k));
  const DataSummary summary = Summarize(
      IoData::FromSamples(std::vector<double>(50, 1.5), y, 0.01, {.input_name = "volts"}));
  EXPECT_THAT(summary.warnings,
              ElementsAre(AllOf(HasSubstr("the input volts never changes"),
                                HasSubstr("constant at 1.5"), HasSubstr("nothing to identify"))));
  EXPECT_FALSE(summary.time_constant_estimate_s.has_value());
}

TEST(Summarize, WarnsWhenTheOutputNeverChanges) {
  std::vector<double> u(20);
  for (std::size_t k = 0; k < u.size(); ++k) u[k] = static_cast<double>(k % 4);
  const DataSummary summary =
      Summarize(IoData::FromSamples(u, std::vector<double>(20, 0.25), 0.01));
  EXPECT_THAT(summary.warnings,
              ElementsAre(HasSubstr("the output y never changes (it is constant at 0.25)")));
}

TEST(Summarize, WarnsWhenTheOutputIsSaturatedAtItsMaximum) {
  const double Ts = 0.001;
  Experiment e = SimulateFirstOrder(0.05, Ts, 5000, 200);
  std::vector<double> sorted = e.y;
  std::sort(sorted.begin(), sorted.end());
  const double limit = sorted[sorted.size() * 9 / 10];  // clip the top 10 %
  for (double& y : e.y) y = std::min(y, limit);
  const double share =
      100.0 * static_cast<double>(std::count(e.y.begin(), e.y.end(), limit)) / 5000.0;
  ASSERT_GE(share, 9.9);
  const DataSummary summary = Summarize(ToIoData(std::move(e), Ts));
  EXPECT_THAT(summary.warnings,
              Contains(AllOf(HasSubstr("the output speed sits exactly at its maximum"),
                             HasSubstr(fmt::format("in {:.1f} % of the samples", share)),
                             HasSubstr("saturated"))));
  EXPECT_THAT(summary.warnings, Not(Contains(HasSubstr("minimum"))));
}

TEST(Summarize, WarnsWhenTheOutputIsSaturatedAtItsMinimum) {
  const double Ts = 0.001;
  Experiment e = SimulateFirstOrder(0.05, Ts, 5000, 200);
  std::vector<double> sorted = e.y;
  std::sort(sorted.begin(), sorted.end());
  const double limit = sorted[sorted.size() / 5];  // clip the bottom 20 %
  for (double& y : e.y) y = std::max(y, limit);
  const DataSummary summary = Summarize(ToIoData(std::move(e), Ts));
  EXPECT_THAT(summary.warnings, Contains(HasSubstr("sits exactly at its minimum")));
}

TEST(ThrowIfUnidentifiable, RefusesAnOutputAtItsLimitInMostSamples) {
  // Clipped at its median, a step response sits at the limit in about half its samples;
  // at the 30th percentile in about 70 %: refused above kMaxSaturatedShare (50 %).
  const double Ts = 0.001;
  for (const auto& [percent, refused] : {std::pair{50, false}, std::pair{30, true}}) {
    Experiment e = SimulateFirstOrder(0.05, Ts, 5000, 200);
    std::vector<double> sorted = e.y;
    std::sort(sorted.begin(), sorted.end());
    const double limit = sorted[sorted.size() * static_cast<std::size_t>(percent) / 100 + 1];
    for (double& y : e.y) y = std::min(y, limit);
    const DataSummary summary = Summarize(ToIoData(std::move(e), Ts));
    if (refused) {
      EXPECT_GT(summary.saturated_share, 0.6);
      EXPECT_THAT([&] { ThrowIfUnidentifiable(summary); },
                  ::testing::ThrowsMessage<InvalidInput>(AllOf(
                      HasSubstr(fmt::format("sits at its limit in {:.0f} % of the samples",
                                            100.0 * summary.saturated_share)),
                      HasSubstr("cannot be identified"))));
    } else {
      EXPECT_LE(summary.saturated_share, 0.5);
      EXPECT_NO_THROW(ThrowIfUnidentifiable(summary));
    }
  }
}

TEST(Summarize, DoesNotWarnAboutSaturationBelowFivePercentOfSamples) {
  const double Ts = 0.001;
  Experiment e = SimulateFirstOrder(0.05, Ts, 5000, 200);
  std::vector<double> sorted = e.y;
  std::sort(sorted.begin(), sorted.end());
  const double limit = sorted[sorted.size() * 97 / 100];  // clip the top 3 %
  for (double& y : e.y) y = std::min(y, limit);
  const DataSummary summary = Summarize(ToIoData(std::move(e), Ts));
  EXPECT_THAT(summary.warnings, Not(Contains(HasSubstr("saturated"))));
}

TEST(Summarize, DoesNotMistakeTheInitialRestForSaturation) {
  // A noise-free step test: 200 of 700 samples at rest (y exactly 0) before the step,
  // then 10 time constants of response.
  const double Ts = 0.001, a = std::exp(-Ts / 0.05);
  std::vector<double> u(700), y(700, 0.0);
  for (std::size_t k = 0; k < u.size(); ++k) u[k] = k < 200 ? 0.0 : 1.0;
  for (std::size_t k = 1; k < y.size(); ++k) y[k] = a * y[k - 1] + (1.0 - a) * u[k - 1];
  const DataSummary summary = Summarize(IoData::FromSamples(u, y, Ts));
  EXPECT_THAT(summary.warnings, IsEmpty());
  EXPECT_THAT(summary.time_constant_estimate_s, Optional(::testing::DoubleNear(0.05, 1e-6)));
}

TEST(Summarize, WarnsWhenTheOutputIsCoarselyQuantised) {
  // Range about 3, quantum 0.05: about 60 levels.
  const double Ts = 0.001;
  Experiment e = SimulateFirstOrder(0.05, Ts, 5000, 200);
  for (double& y : e.y) y = 0.05 * std::round(y / 0.05);
  const DataSummary summary = Summarize(ToIoData(std::move(e), Ts));
  EXPECT_THAT(summary.warnings, Contains(AllOf(HasSubstr("the output speed looks quantised"),
                                               HasSubstr("steps of 0.05"))));
}

TEST(Summarize, DoesNotWarnWhenTheOutputIsFinelyQuantised) {
  // Quantum 1e-4 over a range of about 3: tens of thousands of levels.
  const double Ts = 0.001;
  Experiment e = SimulateFirstOrder(0.05, Ts, 5000, 200);
  for (double& y : e.y) y = 1e-4 * std::round(y / 1e-4);
  const DataSummary summary = Summarize(ToIoData(std::move(e), Ts));
  EXPECT_THAT(summary.warnings, Not(Contains(HasSubstr("quantised"))));
}

TEST(Summarize, DoesNotMistakeAShortUnquantisedRecordForAQuantisedOne) {
  // Ten distinct values: range / smallest gap is small, but nothing repeats.
  const std::vector<double> y = {0.0, 0.31, 0.52, 0.9, 0.71, 0.4, 0.2, 0.65, 0.8, 0.1};
  const std::vector<double> u = {1, 0, 1, 1, 0, 0, 1, 0, 1, 0};
  const DataSummary summary = Summarize(IoData::FromSamples(u, y, 0.1));
  EXPECT_THAT(summary.warnings, Not(Contains(HasSubstr("quantised"))));
}

TEST(Summarize, WarnsWhenThereAreFewSamplesPerTimeConstant) {
  const double tau = 0.002, Ts = 0.001;  // two samples per time constant
  const DataSummary summary = Summarize(ToIoData(SimulateFirstOrder(tau, Ts, 2000, 10), Ts));
  ASSERT_TRUE(summary.time_constant_estimate_s.has_value());
  EXPECT_NEAR(*summary.time_constant_estimate_s, tau, 1e-6 * tau);
  EXPECT_THAT(summary.warnings, ElementsAre(HasSubstr("only 2 samples per time constant")));
}

TEST(Summarize, WarnsWhenTheDataIsHeavilyOversampled) {
  const double tau = 5.0, Ts = 0.001;  // 5000 samples per time constant
  const DataSummary summary = Summarize(ToIoData(SimulateFirstOrder(tau, Ts, 100000, 10000), Ts));
  ASSERT_TRUE(summary.time_constant_estimate_s.has_value());
  EXPECT_NEAR(*summary.time_constant_estimate_s, tau, 1e-3 * tau);
  EXPECT_THAT(summary.warnings, ElementsAre(AllOf(HasSubstr("about 5000 samples per time constant"),
                                                  HasSubstr("oversampled"))));
}

TEST(Summarize, GivesNoTimeConstantForAnIntegratingOutput) {
  // y[k] = y[k-1] + u[k-1]: a = 1, no finite time constant.
  std::vector<double> u(100), y(100, 0.0);
  for (std::size_t k = 0; k < u.size(); ++k) u[k] = (k / 7) % 2 == 0 ? 1.0 : -0.5;
  for (std::size_t k = 1; k < y.size(); ++k) y[k] = y[k - 1] + u[k - 1];
  const DataSummary summary = Summarize(IoData::FromSamples(u, y, 0.01));
  EXPECT_FALSE(summary.time_constant_estimate_s.has_value());
}

TEST(Summarize, WarnsWhenTheTimeColumnLooksLikeMilliseconds) {
  const Experiment e = SimulateFirstOrder(50.0, 1.0, 1000, 200);
  std::vector<double> time(1000);
  for (std::size_t k = 0; k < time.size(); ++k) time[k] = 1000.0 + static_cast<double>(k);
  const DataSummary summary = Summarize(IoData(time, e.u, e.y, 1.0));
  EXPECT_THAT(summary.warnings,
              ElementsAre("sample time 1 s looks implausible; is the time column in "
                          "milliseconds or sample numbers?"));
}

TEST(Summarize, DoesNotQuestionWholeSecondStepsFromANonIntegerStart) {
  const Experiment e = SimulateFirstOrder(50.0, 1.0, 1000, 200);
  std::vector<double> time(1000);
  for (std::size_t k = 0; k < time.size(); ++k) time[k] = 0.5 + static_cast<double>(k);
  const DataSummary summary = Summarize(IoData(time, e.u, e.y, 1.0));
  EXPECT_THAT(summary.warnings, IsEmpty());
  EXPECT_THAT(summary.time_constant_estimate_s, Optional(::testing::DoubleNear(50.0, 1e-4)));
}

TEST(Summarize, WritesEachWarningAsOneSentence) {
  // A record that triggers several warnings at once.
  std::vector<double> u(200), y(200);
  for (std::size_t k = 0; k < u.size(); ++k) {
    u[k] = 3.0;
    y[k] = std::min(1.0, 0.25 * std::round(4.0 * std::sin(0.05 * static_cast<double>(k))));
  }
  const DataSummary summary = Summarize(IoData::FromSamples(u, y, 2.0));
  // Constant input, saturated at both ends, quantised, sample time in milliseconds.
  EXPECT_THAT(summary.warnings, SizeIs(5));
  EXPECT_THAT(summary.warnings, Each(Not(HasSubstr(". "))));
  EXPECT_THAT(summary.warnings, Each(Not(HasSubstr("\n"))));
}

TEST(Summarize, WarnsOfADeadZoneOnTheOneSideTheRecordReaches) {
  // Levels 0, 0.5, ... 5 V (order 3 i mod 11), 2 s holds at 10 ms, into K 2, tau 0.2 s
  // behind a dead zone below 1 V, with seeded noise of 0.02.
  std::mt19937_64 engine(41);
  std::normal_distribution<double> noise(0.0, 0.02);
  const double a = std::exp(-0.01 / 0.2);
  std::vector<double> u, y;
  double x = 0.0;
  for (int i = 0; i < 11; ++i) {
    const double level = 0.5 * ((3 * i) % 11);
    for (int k = 0; k < 200; ++k) {
      u.push_back(level);
      y.push_back(x + noise(engine));
      x = a * x + (1.0 - a) * 2.0 * std::max(0.0, level - 1.0);
    }
  }
  const DataSummary summary = Summarize(IoData::FromSamples(u, y, 0.01));
  EXPECT_TRUE(summary.features.dead_zone.shown);
  EXPECT_THAT(summary.warnings,
              Contains(AllOf(HasSubstr("the output y does not move for u from at most 0 up to about "
                                       "1 (the record holds no level below)"),
                             HasSubstr("a dead zone (static friction)?"))));
}

}  // namespace
}  // namespace identune::ident
