#include "identune/analysis/loop_analysis.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "identune/analysis/error.h"

namespace identune::analysis {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kRel = 1e-6;  // reference values are to 1e-6 relative unless stated

void ExpectRel(double actual, double expected, double rel = kRel) {
  EXPECT_NEAR(actual, expected, rel * std::abs(expected));
}

TEST(AnalyzeLoop, MatlabAllmarginExample) {
  // L = 25/(s^3 + 10 s^2 + 10 s + 10): GM 3.6 at sqrt(10) rad/s, PM 29.1104 deg at
  // 1.7844 rad/s, delay margin 0.2847 s (MATLAB documentation, 4 digits).
  const LoopAnalysis a = AnalyzeLoop(TransferFunction({25}, {1, 10, 10, 10}));
  ExpectRel(*a.margins.gain_margin, 3.6);
  ExpectRel(*a.margins.phase_crossover_rad_per_s, std::sqrt(10.0));
  EXPECT_NEAR(*a.margins.phase_margin_deg, 29.1104, 5e-5);
  EXPECT_NEAR(*a.margins.gain_crossover_rad_per_s, 1.7844, 5e-5);
  EXPECT_NEAR(*a.margins.delay_margin_s, 0.2847, 5e-5);
  EXPECT_TRUE(a.nyquist.stable);
}

TEST(AnalyzeLoop, TripleLagHasGainMarginExactlyFour) {
  // L = 2/(s+1)^3: phase -180 at w = sqrt(3), |L| = 2/8; |L| = 1 at w = sqrt(2^(2/3) - 1).
  const LoopAnalysis a = AnalyzeLoop(TransferFunction({2}, {1, 3, 3, 1}));
  ExpectRel(*a.margins.gain_margin, 4.0);
  ExpectRel(*a.margins.phase_crossover_rad_per_s, std::sqrt(3.0));
  ExpectRel(*a.margins.phase_margin_deg, 67.598066);
  ExpectRel(*a.margins.gain_crossover_rad_per_s, std::sqrt(std::pow(2.0, 2.0 / 3.0) - 1.0));
  ExpectRel(*a.margins.gain_margin_db, 20.0 * std::log10(4.0));
}

TEST(AnalyzeLoop, DoubleIntegratorPhaseIsUnwrappedFromLowFrequency) {
  // L = (s + 0.1)/(s^2 (s + 1)): starts at -180 degrees; PM 44.459327 deg at 0.79067362.
  const LoopAnalysis a = AnalyzeLoop(TransferFunction({1, 0.1}, {1, 1, 0, 0}));
  ExpectRel(*a.margins.phase_margin_deg, 44.459327);
  ExpectRel(*a.margins.gain_crossover_rad_per_s, 0.79067362);
  EXPECT_TRUE(a.nyquist.stable);
}

TEST(AnalyzeLoop, PeakSensitivityOfThirdOrderLoop) {
  // L = 1/(s^3 + 2 s^2 + 3 s + 4): GM 2 at sqrt(3); Ms = 2.3982185 at 1.6620203 rad/s.
  const LoopAnalysis a = AnalyzeLoop(TransferFunction({1}, {1, 2, 3, 4}));
  ExpectRel(*a.margins.gain_margin, 2.0);
  ExpectRel(*a.margins.phase_crossover_rad_per_s, std::sqrt(3.0));
  ExpectRel(a.peaks.Ms, 2.3982185);
  ExpectRel(a.peaks.Ms_frequency_rad_per_s, 1.6620203);
}

TEST(AnalyzeLoop, NonMinimumPhaseLoopGainMargin300) {
  // L = 0.01 (10 - s)/((2 + s)(1 + s)): GM 300 at sqrt(32).
  const LoopAnalysis a = AnalyzeLoop(TransferFunction({-0.01, 0.1}, {1, 3, 2}));
  ExpectRel(*a.margins.gain_margin, 300.0);
  ExpectRel(*a.margins.phase_crossover_rad_per_s, std::sqrt(32.0));
  EXPECT_FALSE(a.margins.phase_margin_deg.has_value());  // |L| < 1 everywhere
}

TEST(AnalyzeLoop, GainCrossoverExactlyOnAGridPointIsFoundOnce) {
  // sqrt(2)/(s + 1): |L(j1)| = 1 and w = 1 = |pole| is a grid point; PM = 180 - 45.
  const LoopAnalysis a = AnalyzeLoop(TransferFunction({std::sqrt(2.0)}, {1, 1}));
  ASSERT_EQ(a.margins.gain_crossings.size(), 1u);
  ExpectRel(a.margins.gain_crossings[0].frequency_rad_per_s, 1.0, 1e-9);
  ExpectRel(*a.margins.phase_margin_deg, 135.0);
}

TEST(AnalyzeLoop, NyquistVerdictMatchesClosedLoopPoles) {
  // Rational loops: the closed-loop poles are the roots of den + num.
  struct Case {
    TransferFunction L;
  };
  const std::vector<TransferFunction> loops = {
      TransferFunction({10}, {1, 3, 3, 1}),  // (s+1)^3 + 10: two RHP roots
      TransferFunction({2}, {1, -1}),        // open-loop unstable, closed loop s + 1
      TransferFunction({0.5}, {1, -1}),      // s - 0.5: one RHP root
      TransferFunction({1, 0.1}, {1, 1, 0, 0}),
      TransferFunction({25}, {1, 10, 10, 10}),
      TransferFunction({60}, {1, 10, 10, 10}),  // GM 3.6: a gain of 60 is unstable
      // A PID's 1/s on an integrating plant: an exact double pole at s = 0, which root
      // finding alone would split into +-1e-8 j.
      TransferFunction({3, 2, 1}, {1, 6, 5, 0, 0}),
      TransferFunction({30, 20, 10}, {1, 6, 5, 0, 0}),
  };
  for (const TransferFunction& L : loops) {
    std::vector<double> closed = L.den();
    for (std::size_t i = 0; i < L.num().size(); ++i)
      closed[closed.size() - 1 - i] += L.num()[L.num().size() - 1 - i];
    int rhp = 0;
    for (const auto& p : TransferFunction({1}, closed).Poles()) rhp += p.real() > 0 ? 1 : 0;
    const LoopAnalysis a = AnalyzeLoop(L);
    EXPECT_EQ(a.nyquist.closed_loop_rhp_poles, rhp) << L.den()[1];
    EXPECT_EQ(a.nyquist.stable, rhp == 0);
  }
}

TEST(AnalyzeLoop, DelayedLoopStabilityFollowsTheDelayMargin) {
  // L = e^(-theta s)/s: PM 90 deg at w = 1, delay margin pi/2 s; unstable beyond it.
  ExpectRel(*AnalyzeLoop(TransferFunction({1}, {1, 0}, 0.0)).margins.delay_margin_s,
            std::numbers::pi / 2);
  EXPECT_TRUE(AnalyzeLoop(TransferFunction({1}, {1, 0}, 1.5)).nyquist.stable);
  const LoopAnalysis unstable = AnalyzeLoop(TransferFunction({1}, {1, 0}, 1.65));
  EXPECT_FALSE(unstable.nyquist.stable);
  EXPECT_EQ(unstable.nyquist.closed_loop_rhp_poles, 2);
}

TEST(AnalyzeLoop, PeakSensitivityWithExactDelayMatchesADenseScan) {
  // The paper's plant with a proportional gain 1.5 and its 18.8 ms deadtime. Independent:
  // a brute-force scan of |1/(1 + L(jw))| on 2 million points, refined locally.
  const TransferFunction L({1.5 * 1778}, {1, 81.15, 1813}, 0.0188);
  const LoopAnalysis a = AnalyzeLoop(L);
  double best = 0.0, at = 0.0;
  for (int i = 0; i <= 2000000; ++i) {
    const double w = 1.0 + i * 1e-4;  // 1 .. 201 rad/s
    const double s = 1.0 / std::abs(1.0 + L.Evaluate({0.0, w}));
    if (s > best) {
      best = s;
      at = w;
    }
  }
  ExpectRel(a.peaks.Ms, best, 1e-8);
  EXPECT_NEAR(a.peaks.Ms_frequency_rad_per_s, at, 2e-4);
  EXPECT_TRUE(a.nyquist.stable);
}

TEST(ComputeUltimateGain, FirstOrderWithDelay) {
  // 1/(s + 1) e^(-s): phase -180 where atan(w) + w = pi (w = 2.028758); Ku = sqrt(1 + w^2).
  const UltimateGain u = ComputeUltimateGain(TransferFunction({1}, {1, 1}, 1.0));
  ASSERT_TRUE(u.w180_rad_per_s.has_value());
  const double w = *u.w180_rad_per_s;
  EXPECT_NEAR(std::atan(w) + w, std::numbers::pi, 1e-12);
  ExpectRel(*u.Ku, std::sqrt(1 + w * w));
  ExpectRel(*u.Tu_s, 2 * std::numbers::pi / w);
}

TEST(ComputeSampledLoopCurves, SensitivityCurvePeaksAtTheSampledMs) {
  // A PI (Kp 0.5, bi 0.05) on the sampled paper plant: the curve's peak of |S| is the
  // analysis's Ms up to the grid (0.02 dB with 3000 points), and its points are C(z) G(z).
  const SampledPlant plant(TransferFunction({1778}, {1, 81.15, 1813}, 0.0188), 0.001);
  const DiscreteFilter pi{{0.5, -0.5 + 0.05}, {1.0, -1.0}};
  const LoopAnalysis a = AnalyzeSampledLoop(plant, pi);
  const LoopCurves c = ComputeSampledLoopCurves(plant, pi, 3000);
  double peak_db = -1e300;
  for (const double v : c.sensitivity_db) peak_db = std::max(peak_db, v);
  EXPECT_NEAR(peak_db, 20 * std::log10(a.peaks.Ms), 0.02);
  EXPECT_LE(peak_db, 20 * std::log10(a.peaks.Ms) + 1e-9);
  EXPECT_DOUBLE_EQ(c.frequency_rad_per_s.back(), std::numbers::pi / 0.001);
  const double w = c.frequency_rad_per_s[7];
  const std::complex<double> z = std::polar(1.0, w * 0.001);
  const std::complex<double> L = (0.5 + (-0.45) / z) / (1.0 - 1.0 / z) * plant.Evaluate(z);
  EXPECT_NEAR(c.nyquist_real[7], L.real(), 1e-9 * std::abs(L));
  EXPECT_NEAR(c.nyquist_imag[7], L.imag(), 1e-9 * std::abs(L));
}

TEST(ComputeLoopCurves, SensitivityCurvePeaksAtMs) {
  const TransferFunction L({1}, {1, 2, 3, 4});
  const LoopCurves c = ComputeLoopCurves(L, 2000);
  ASSERT_EQ(c.frequency_rad_per_s.size(), 2000u);
  double peak_db = -1e300;
  for (const double v : c.sensitivity_db) peak_db = std::max(peak_db, v);
  // The grid misses the exact maximiser: within 0.01 dB of Ms = 2.3982185.
  EXPECT_NEAR(peak_db, 20 * std::log10(2.3982185), 0.01);
  EXPECT_NEAR(c.loop_phase_deg.front(), 0.0, 0.1);  // type 0: phase starts at 0
  // Points lie on L(jw).
  const auto L5 = L.Evaluate({0.0, c.frequency_rad_per_s[5]});
  EXPECT_DOUBLE_EQ(c.nyquist_real[5], L5.real());
  EXPECT_DOUBLE_EQ(c.nyquist_imag[5], L5.imag());
}

TEST(AnalyzeLoop, PaperTable3LoopMsMatchesADenseScan) {
  // The paper's controller (Table 3, N = 10) on its plant (Eq. 19) with the exact 18.8 ms
  // deadtime; independent: a brute-force scan on 2 million points.
  const TransferFunction C(
      {1.5396 * (0.5203 * 0.001808 + 0.5203 * 0.01808), 1.5396 * (0.5203 + 0.001808), 1.5396},
      {0.5203 * 0.001808, 0.5203, 0.0});
  const TransferFunction L = Series(C, TransferFunction({1778}, {1, 81.15, 1813}, 0.0188));
  const LoopAnalysis a = AnalyzeLoop(L);
  double best = 0.0;
  for (int i = 0; i <= 2000000; ++i) {
    best = std::max(best, 1.0 / std::abs(1.0 + L.Evaluate({0.0, 1.0 + i * 1e-4})));
  }
  ExpectRel(a.peaks.Ms, best, 1e-8);
  EXPECT_TRUE(a.nyquist.stable);
}

// The sampled loop of K/(tau s + 1) with a whole-sample deadtime d and a P controller:
// y[k+1] = a y[k] + K (1 - a) u[k-d], u = -Kp y, so the closed-loop poles are the roots of
// z^(d+1) - a z^d + Kp K (1 - a): an independent reference.
int UnstableClosedLoopPoles(double Kp, double K, double a, int d) {
  std::vector<double> poly(static_cast<std::size_t>(d) + 2, 0.0);
  poly[0] = 1.0;
  poly[1] = -a;
  poly.back() += Kp * K * (1.0 - a);
  int count = 0;
  for (const auto& p : TransferFunction({1.0}, poly).Poles()) count += std::abs(p) > 1.0 ? 1 : 0;
  return count;
}

TEST(AnalyzeSampledLoop, NyquistVerdictMatchesTheClosedLoopPolesOfTheSampledLoop) {
  const double K = 2.0, tau = 0.05, Ts = 0.01;
  const int d = 3;
  const SampledPlant plant(TransferFunction({K}, {tau, 1.0}, d * Ts), Ts);
  const double a = std::exp(-Ts / tau);
  for (const double Kp : {0.2, 0.5, 1.0, 2.0, 4.0}) {
    const LoopAnalysis l = AnalyzeSampledLoop(plant, {{Kp}, {1.0}});
    EXPECT_EQ(l.nyquist.closed_loop_rhp_poles, UnstableClosedLoopPoles(Kp, K, a, d)) << Kp;
  }
}

TEST(AnalyzeSampledLoop, GainMarginIsTheGainThatPutsAClosedLoopPoleOnTheUnitCircle) {
  const double K = 2.0, tau = 0.05, Ts = 0.01;
  const int d = 3;
  const SampledPlant plant(TransferFunction({K}, {tau, 1.0}, d * Ts), Ts);
  const double a = std::exp(-Ts / tau);
  const LoopAnalysis l = AnalyzeSampledLoop(plant, {{1.0}, {1.0}});
  ASSERT_TRUE(l.margins.gain_margin.has_value());
  // Independent: bisect the gain at which the closed loop becomes unstable.
  double lo = 0.01, hi = 100.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = std::sqrt(lo * hi);
    (UnstableClosedLoopPoles(mid, K, a, d) > 0 ? hi : lo) = mid;
  }
  ExpectRel(*l.margins.gain_margin, lo, 1e-6);
}

TEST(AnalyzeSampledLoop, PiControllerIntegratorStartsThePhaseAtMinus90Degrees) {
  // C(z) = Kp + bi z^-1/(1 - z^-1) = (Kp + (bi - Kp) z^-1)/(1 - z^-1) on the paper's plant.
  const SampledPlant plant(TransferFunction({1778}, {1, 81.15, 1813}, 0.0188), 0.001);
  const double Kp = 0.5, bi = Kp * 0.001 / 0.05;
  const LoopAnalysis l = AnalyzeSampledLoop(plant, {{Kp, bi - Kp}, {1.0, -1.0}});
  EXPECT_TRUE(l.nyquist.stable);
  ASSERT_TRUE(l.margins.phase_margin_deg.has_value());
  EXPECT_GT(*l.margins.phase_margin_deg, 0.0);
  EXPECT_LT(*l.margins.phase_margin_deg, 180.0);
  // The sampled loop has extra lag (the hold: about half a sample) compared with the
  // continuous one, so its phase margin is smaller.
  const TransferFunction C({Kp * 0.05, Kp}, {0.05, 0.0});
  const LoopAnalysis continuous =
      AnalyzeLoop(Series(C, TransferFunction({1778}, {1, 81.15, 1813}, 0.0188)));
  EXPECT_LT(*l.margins.phase_margin_deg, *continuous.margins.phase_margin_deg);
  EXPECT_NEAR(*l.margins.phase_margin_deg, *continuous.margins.phase_margin_deg, 5.0);
}

TEST(AnalyzeLoop, RefusesImaginaryAxisPolesOtherThanTheOrigin) {
  EXPECT_THAT(
      [] {
        AnalyzeLoop(TransferFunction({1}, {1, 0, 4}));
      },
      ThrowsMessage<InvalidInput>(HasSubstr("on the imaginary axis")));
}

}  // namespace
}  // namespace identune::analysis
