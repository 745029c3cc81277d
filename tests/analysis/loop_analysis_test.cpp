#include "identune/analysis/loop_analysis.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include "identune/analysis/error.h"

namespace identune::analysis {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// Reference values are closed forms worked in the comments, or were computed
// independently with NumPy/SciPy 1.10 (brentq on |L(jw)| = 1 or on the phase condition to
// 1e-15, bounded scalar minimisation of -|S(jw)| to 1e-12 in w, numpy.roots for
// closed-loop polynomials, scipy.linalg.expm for the sampled plant), to the digits shown.
// They are asserted to 1e-6 relative unless stated.
constexpr double kRel = 1e-6;

void ExpectRel(double actual, double expected, double rel = kRel) {
  EXPECT_NEAR(actual, expected, rel * std::abs(expected));
}

TEST(AnalyzeLoop, MatlabAllmarginExample) {
  // L = 25/(s^3 + 10 s^2 + 10 s + 10): GM 3.6 at sqrt(10) rad/s, PM 29.1104 deg at
  // 1.7844 rad/s, delay margin 0.2847 s (MATLAB documentation of margin/allmargin, 4
  // digits). Closed form of the gain margin: den(jw) = (10 - 10 w^2) + j (10 w - w^3) is
  // real at w = sqrt(10), where it is -90, so GM = 90/25. SciPy (brentq on |L| = 1):
  // wc = 1.7844356208, PM = 29.110369130 deg, delay margin PM/wc = 0.28472407851 s.
  const LoopAnalysis a = AnalyzeLoop(TransferFunction({25}, {1, 10, 10, 10}));
  ExpectRel(*a.margins.gain_margin, 3.6);
  ExpectRel(*a.margins.phase_crossover_rad_per_s, std::sqrt(10.0));
  EXPECT_NEAR(*a.margins.phase_margin_deg, 29.1104, 5e-5);
  EXPECT_NEAR(*a.margins.gain_crossover_rad_per_s, 1.7844, 5e-5);
  EXPECT_NEAR(*a.margins.delay_margin_s, 0.2847, 5e-5);
  ExpectRel(*a.margins.phase_margin_deg, 29.110369130);
  ExpectRel(*a.margins.gain_crossover_rad_per_s, 1.7844356208);
  ExpectRel(*a.margins.delay_margin_s, 0.28472407851);
  EXPECT_TRUE(a.nyquist.stable);
}

TEST(AnalyzeLoop, TripleLagHasGainMarginExactlyFour) {
  // L = 2/(s+1)^3: phase -3 atan(w) = -180 at w = sqrt(3), |L| = 2/8 there; |L| = 1 at
  // wc = sqrt(2^(2/3) - 1), so PM = 180 - 3 atan(wc) = 67.598066 deg.
  const LoopAnalysis a = AnalyzeLoop(TransferFunction({2}, {1, 3, 3, 1}));
  const double wc = std::sqrt(std::pow(2.0, 2.0 / 3.0) - 1.0);
  ExpectRel(*a.margins.gain_margin, 4.0);
  ExpectRel(*a.margins.phase_crossover_rad_per_s, std::sqrt(3.0));
  ExpectRel(*a.margins.phase_margin_deg, 180.0 - 3.0 * std::atan(wc) * 180.0 / std::numbers::pi);
  ExpectRel(*a.margins.gain_crossover_rad_per_s, wc);
  ExpectRel(*a.margins.gain_margin_db, 20.0 * std::log10(4.0));
}

TEST(AnalyzeLoop, DoubleIntegratorPhaseIsUnwrappedFromLowFrequency) {
  // L = (s + 0.1)/(s^2 (s + 1)): starts at -180 degrees. |L| = 1 where x = w^2 solves
  // x^3 + x^2 - x - 0.01 = 0 (|L|^2 = (x + 0.01)/(x^2 (x + 1))): wc = 0.79067362436
  // (brentq), and PM = atan(wc/0.1) - atan(wc) = 44.459327342 deg.
  const LoopAnalysis a = AnalyzeLoop(TransferFunction({1, 0.1}, {1, 1, 0, 0}));
  ExpectRel(*a.margins.phase_margin_deg, 44.459327);
  ExpectRel(*a.margins.gain_crossover_rad_per_s, 0.79067362);
  EXPECT_TRUE(a.nyquist.stable);
}

TEST(AnalyzeLoop, PeakSensitivityOfThirdOrderLoop) {
  // L = 1/(s^3 + 2 s^2 + 3 s + 4): den(jw) = (4 - 2 w^2) + j (3 w - w^3) is real at
  // w = sqrt(3), where it is -2: GM 2. Ms = 2.3982185484 at 1.6620202904 rad/s (SciPy:
  // bounded minimisation of -|1/(1 + L(jw))| on [1, 2.5]).
  const LoopAnalysis a = AnalyzeLoop(TransferFunction({1}, {1, 2, 3, 4}));
  ExpectRel(*a.margins.gain_margin, 2.0);
  ExpectRel(*a.margins.phase_crossover_rad_per_s, std::sqrt(3.0));
  ExpectRel(a.peaks.Ms, 2.3982185);
  ExpectRel(a.peaks.Ms_frequency_rad_per_s, 1.6620203);
}

TEST(AnalyzeLoop, NonMinimumPhaseLoopGainMargin300) {
  // L = 0.01 (10 - s)/((2 + s)(1 + s)): num(jw) conj(den(jw)) = 0.01 ((20 - 13 w^2) +
  // j (w^3 - 32 w)) is real at w = sqrt(32), where L = 0.01 (-396)/|den|^2 = -3.96/1188 =
  // -1/300: GM 300. |L| <= L(0) = 0.05.
  const LoopAnalysis a = AnalyzeLoop(TransferFunction({-0.01, 0.1}, {1, 3, 2}));
  ExpectRel(*a.margins.gain_margin, 300.0);
  ExpectRel(*a.margins.phase_crossover_rad_per_s, std::sqrt(32.0));
  EXPECT_FALSE(a.margins.phase_margin_deg.has_value());  // |L| < 1 everywhere
}

TEST(AnalyzeLoop, GainCrossoverExactlyOnAGridPointIsFoundOnce) {
  // sqrt(2)/(s + 1): |L(j1)| = sqrt(2)/sqrt(2) = 1 and w = 1 = |pole| is a grid point;
  // PM = 180 - atan(1) = 135 deg.
  const LoopAnalysis a = AnalyzeLoop(TransferFunction({std::sqrt(2.0)}, {1, 1}));
  ASSERT_EQ(a.margins.gain_crossings.size(), 1u);
  ExpectRel(a.margins.gain_crossings[0].frequency_rad_per_s, 1.0, 1e-9);
  ExpectRel(*a.margins.phase_margin_deg, 135.0);
}

TEST(AnalyzeLoop, NyquistVerdictMatchesClosedLoopPoles) {
  // Rational loops: the closed-loop poles are the roots of den + num, counted by Routh-
  // Hurwitz (a cubic s^3 + a s^2 + b s + c with a, b, c > 0 is stable iff a b > c) and
  // confirmed with numpy.roots.
  struct Case {
    TransferFunction L;
    int rhp;
  };
  const std::vector<Case> cases = {
      // s^3 + 3 s^2 + 3 s + 11: 9 < 11, roots 0.0772 +- 1.8658 j and -3.1544.
      {TransferFunction({10}, {1, 3, 3, 1}), 2},
      {TransferFunction({2}, {1, -1}), 0},    // open-loop unstable, closed loop s + 1
      {TransferFunction({0.5}, {1, -1}), 1},  // s - 0.5
      // s^3 + s^2 + s + 0.1: 1 > 0.1.
      {TransferFunction({1, 0.1}, {1, 1, 0, 0}), 0},
      // s^3 + 10 s^2 + 10 s + 10 + k is stable iff 100 > 10 + k, k < 90 = 3.6 x 25 (GM).
      {TransferFunction({25}, {1, 10, 10, 10}), 0},
      {TransferFunction({60}, {1, 10, 10, 10}), 0},
      {TransferFunction({100}, {1, 10, 10, 10}), 2},  // 100 < 110: -10.089, 0.045 +- 3.302 j
      // A PID's 1/s on an integrating plant: an exact double pole at s = 0, which root
      // finding alone would split into +-1e-8 j. s^4 + 6 s^3 + 8 s^2 + 2 s + 1 and
      // s^4 + 6 s^3 + 35 s^2 + 20 s + 10: Routh's first columns (1, 6, 7.67, 1.22, 1) and
      // (1, 6, 31.7, 18.1, 10) keep their sign.
      {TransferFunction({3, 2, 1}, {1, 6, 5, 0, 0}), 0},
      {TransferFunction({30, 20, 10}, {1, 6, 5, 0, 0}), 0},
  };
  for (const Case& c : cases) {
    const LoopAnalysis a = AnalyzeLoop(c.L);
    EXPECT_EQ(a.nyquist.closed_loop_rhp_poles, c.rhp) << c.L.num()[0] << " " << c.L.den()[1];
    EXPECT_EQ(a.nyquist.stable, c.rhp == 0);
  }
}

TEST(AnalyzeLoop, DelayedLoopStabilityFollowsTheDelayMargin) {
  // L = e^(-theta s)/s: |L(jw)| = 1/w, PM 90 deg at w = 1, delay margin pi/2 s; unstable
  // beyond it. 1 + L = 0 puts a root on the imaginary axis only at s = +-j with
  // theta = pi/2 + 2 pi k, so for pi/2 < theta < 5 pi/2 exactly one pair is in the RHP.
  ExpectRel(*AnalyzeLoop(TransferFunction({1}, {1, 0}, 0.0)).margins.delay_margin_s,
            std::numbers::pi / 2);
  EXPECT_TRUE(AnalyzeLoop(TransferFunction({1}, {1, 0}, 1.5)).nyquist.stable);
  const LoopAnalysis unstable = AnalyzeLoop(TransferFunction({1}, {1, 0}, 1.65));
  EXPECT_FALSE(unstable.nyquist.stable);
  EXPECT_EQ(unstable.nyquist.closed_loop_rhp_poles, 2);
}

TEST(AnalyzeLoop, PeakSensitivityWithExactDelayMatchesADenseScan) {
  // The paper's plant with a proportional gain 1.5 and its 18.8 ms deadtime. Independent:
  // NumPy's scan of |1/(1 + L(jw))| on 2 million points of 1..201 rad/s, refined by
  // bounded minimisation: Ms = 2.1262128077 at 55.523797 rad/s.
  const TransferFunction L({1.5 * 1778}, {1, 81.15, 1813}, 0.0188);
  const LoopAnalysis a = AnalyzeLoop(L);
  ExpectRel(a.peaks.Ms, 2.1262128077, 1e-9);
  EXPECT_NEAR(a.peaks.Ms_frequency_rad_per_s, 55.523797, 2e-4);
  EXPECT_TRUE(a.nyquist.stable);
}

TEST(ComputeUltimateGain, FirstOrderWithDelay) {
  // 1/(s + 1) e^(-s): phase -180 where atan(w) + w = pi, w = 2.0287578381 (brentq);
  // Ku = 1/|G(jw)| = sqrt(1 + w^2) = 2.2618263341, Tu = 2 pi/w = 3.0970602746 s.
  const UltimateGain u = ComputeUltimateGain(TransferFunction({1}, {1, 1}, 1.0));
  ASSERT_TRUE(u.w180_rad_per_s.has_value());
  const double w = *u.w180_rad_per_s;
  EXPECT_NEAR(std::atan(w) + w, std::numbers::pi, 1e-12);
  ExpectRel(w, 2.0287578381, 1e-9);
  ExpectRel(*u.Ku, 2.2618263341);
  ExpectRel(*u.Tu_s, 3.0970602746);
}

TEST(ComputeUltimateGain, EndsOnABiproperDelayedPlantWhoseGainStaysAboveOne) {
  // (2 s + 1)/(s + 1) e^(-0.1 s): |G| rises from 1 to 2 and the deadtime turns the phase
  // forever (before, the grid ran 40 decades up and the crossing count never ended). The
  // first phase crossing, 0.1 w - atan(2 w) + atan(w) = pi, by bisection here.
  double lo = 1.0, hi = 100.0;
  const auto excess = [](double w) { return 0.1 * w - std::atan(2 * w) + std::atan(w); };
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (excess(mid) < std::numbers::pi ? lo : hi) = mid;
  }
  const double w180 = 0.5 * (lo + hi);
  const double ku = std::sqrt((1 + w180 * w180) / (1 + 4 * w180 * w180));
  const UltimateGain u = ComputeUltimateGain(TransferFunction({2, 1}, {1, 1}, 0.1));
  ASSERT_TRUE(u.w180_rad_per_s.has_value());
  ExpectRel(*u.w180_rad_per_s, w180, 1e-9);
  ExpectRel(*u.Ku, ku, 1e-9);
}

TEST(ComputeSampledLoopCurves, SensitivityCurvePeaksAtTheSampledMs) {
  // A PI (Kp 0.5, bi 0.05) on the sampled paper plant: the curve's peak of |S| is the
  // analysis's Ms up to the grid (0.02 dB with 3000 points), and its points are C(z) G(z)
  // (consistency of the curves with the analysis and with SampledPlant::Evaluate, whose
  // values discretization_test and the sampled tests below check independently).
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
  // The grid misses the exact maximiser: within 0.01 dB of Ms = 2.3982185 (SciPy, as in
  // PeakSensitivityOfThirdOrderLoop).
  EXPECT_NEAR(peak_db, 20 * std::log10(2.3982185), 0.01);
  EXPECT_NEAR(c.loop_phase_deg.front(), 0.0, 0.1);  // type 0: phase starts at arg L(0) = 0
  // Points lie on L(jw).
  const auto L5 = L.Evaluate({0.0, c.frequency_rad_per_s[5]});
  EXPECT_DOUBLE_EQ(c.nyquist_real[5], L5.real());
  EXPECT_DOUBLE_EQ(c.nyquist_imag[5], L5.imag());
}

TEST(AnalyzeLoop, PaperTable3LoopMsMatchesADenseScan) {
  // The paper's controller (Table 3, N = 10) on its plant (Eq. 19) with the exact 18.8 ms
  // deadtime. C = Kp (1 + 1/(Ti s) + Td s/(Td/N s + 1)) over the common denominator
  // Ti s (Td/N s + 1). Independent: NumPy's scan of |1/(1 + L(jw))| on 2 million points
  // of 1..201 rad/s (and 4 million of 0.01..2000), refined by bounded minimisation:
  // Ms = 2.3596903183 at 85.662423 rad/s.
  const TransferFunction C(
      {1.5396 * (0.5203 * 0.001808 + 0.5203 * 0.01808), 1.5396 * (0.5203 + 0.001808), 1.5396},
      {0.5203 * 0.001808, 0.5203, 0.0});
  const TransferFunction L = Series(C, TransferFunction({1778}, {1, 81.15, 1813}, 0.0188));
  const LoopAnalysis a = AnalyzeLoop(L);
  ExpectRel(a.peaks.Ms, 2.3596903183, 1e-9);
  EXPECT_NEAR(a.peaks.Ms_frequency_rad_per_s, 85.662423, 2e-4);
  EXPECT_TRUE(a.nyquist.stable);
}

// The sampled loop of K/(tau s + 1) with a whole-sample deadtime d and a P controller:
// y[k+1] = a y[k] + K (1 - a) u[k-d], a = e^(-Ts/tau), u = -Kp y, so the closed-loop poles
// are the roots of z^(d+1) - a z^d + Kp K (1 - a). With K = 2, tau = 0.05, Ts = 0.01,
// d = 3 (numpy.roots): none outside the unit circle for Kp = 0.2, 0.5, 1; two for 2, 4.
TEST(AnalyzeSampledLoop, NyquistVerdictMatchesTheClosedLoopPolesOfTheSampledLoop) {
  const double K = 2.0, tau = 0.05, Ts = 0.01;
  const int d = 3;
  const SampledPlant plant(TransferFunction({K}, {tau, 1.0}, d * Ts), Ts);
  const std::vector<std::pair<double, int>> cases = {
      {0.2, 0}, {0.5, 0}, {1.0, 0}, {2.0, 2}, {4.0, 2}};
  for (const auto& [Kp, outside] : cases) {
    const LoopAnalysis l = AnalyzeSampledLoop(plant, {{Kp}, {1.0}});
    EXPECT_EQ(l.nyquist.closed_loop_rhp_poles, outside) << Kp;
  }
}

// A sampled refined PID (N 99) on 1/(s (s + 1)) e^(-0.1 s) at Ts = 12.5 ms: |C S| peaks at
// 245.14 rad/s, between the grid's last two points below Nyquist (251.33 rad/s), where the
// analysis read the end point's 68.05282 before an end's maximum was refined too. Reference:
// NumPy's scan of |C/(1 + G C)| on 4 million points of (0, pi/Ts], G(z) the ZOH plant
// written out, ((Ts - 1 + e^-Ts) z + 1 - e^-Ts - Ts e^-Ts)/((z - 1)(z - e^-Ts)) z^-8:
// 68.05314775482579 at 245.1416 rad/s (1e-9 relative, the scan's step).
TEST(AnalyzeSampledLoop, MksBetweenTheGridsLastPointsBelowNyquistMatchesADenseScan) {
  const double Ts = 0.0125, Kp = 0.93835682140488086, Ti = 0.96537442887085378;
  const double Td = 1.60960096690831, N = 99.036348;
  const double bi = Kp * Ts / Ti, ad = Td / (Td + N * Ts), bd = Kp * N * ad;
  // C(z) = Kp + bi z^-1/(1 - z^-1) + bd (1 - z^-1)/(1 - ad z^-1), over (1 - z^-1)(1 - ad z^-1).
  const DiscreteFilter C{{Kp + bd, -Kp * (1.0 + ad) + bi - 2.0 * bd, Kp * ad - bi * ad + bd},
                         {1.0, -(1.0 + ad), ad}};
  const SampledPlant plant(TransferFunction({1.0}, {1.0, 1.0, 0.0}, 0.1), Ts);
  const LoopAnalysis l = AnalyzeSampledLoop(plant, C);
  ASSERT_TRUE(l.peaks.Mks.has_value());
  ExpectRel(*l.peaks.Mks, 68.05314775482579, 1e-9);
  ExpectRel(l.peaks.Mks_frequency_rad_per_s.value_or(0.0), 245.1416, 1e-4);
}

TEST(AnalyzeSampledLoop, GainMarginIsTheGainThatPutsAClosedLoopPoleOnTheUnitCircle) {
  // The same loop, Kp = 1. A root z = e^(j w Ts) of z^3 (z - a) + g K (1 - a) needs
  // z^3 (z - a) real and negative: 3 w Ts + arg(e^(j w Ts) - a) = pi, and then
  // g = |e^(j w Ts) - a|/(K (1 - a)). SciPy's brentq: w = 54.643302316 rad/s,
  // g = 1.4367153208 (numpy.roots: stable at 0.999999 g, two poles outside at 1.000001 g).
  const double K = 2.0, tau = 0.05, Ts = 0.01;
  const int d = 3;
  const SampledPlant plant(TransferFunction({K}, {tau, 1.0}, d * Ts), Ts);
  const LoopAnalysis l = AnalyzeSampledLoop(plant, {{1.0}, {1.0}});
  ASSERT_TRUE(l.margins.gain_margin.has_value());
  ExpectRel(*l.margins.gain_margin, 1.4367153208, 1e-6);
  ExpectRel(*l.margins.phase_crossover_rad_per_s, 54.643302316, 1e-6);
}

TEST(AnalyzeSampledLoop, PiControllerIntegratorStartsThePhaseAtMinus90Degrees) {
  // C(z) = Kp + bi z^-1/(1 - z^-1) = (Kp + (bi - Kp) z^-1)/(1 - z^-1) on the paper's plant.
  const SampledPlant plant(TransferFunction({1778}, {1, 81.15, 1813}, 0.0188), 0.001);
  const double Kp = 0.5, bi = Kp * 0.001 / 0.05;
  const LoopAnalysis l = AnalyzeSampledLoop(plant, {{Kp, bi - Kp}, {1.0, -1.0}});
  EXPECT_TRUE(l.nyquist.stable);
  ASSERT_TRUE(l.margins.phase_margin_deg.has_value());
  // The sampled loop has extra lag (the hold: about half a sample) compared with the
  // continuous one, so its phase margin is smaller. Independent (SciPy: the ZOH plant
  // from scipy.linalg.expm of the block matrices, brentq on |L| = 1, the phase unwrapped
  // from 1e-5 of the Nyquist frequency, where it is -90 deg): sampled PM 79.232290 deg at
  // 10.527002 rad/s, continuous C(s) = Kp (1 + 1/(0.05 s)) PM 79.736434 deg at 10.553051.
  ExpectRel(*l.margins.phase_margin_deg, 79.232290);
  ExpectRel(*l.margins.gain_crossover_rad_per_s, 10.527002);
  const TransferFunction C({Kp * 0.05, Kp}, {0.05, 0.0});
  const LoopAnalysis continuous =
      AnalyzeLoop(Series(C, TransferFunction({1778}, {1, 81.15, 1813}, 0.0188)));
  ExpectRel(*continuous.margins.phase_margin_deg, 79.736434);
  ExpectRel(*continuous.margins.gain_crossover_rad_per_s, 10.553051);
  EXPECT_LT(*l.margins.phase_margin_deg, *continuous.margins.phase_margin_deg);
}

TEST(AnalyzeLoop, MksIsTheLimitAtZeroWhenTheControllersIntegratorDominates) {
  // G = 1/(s + 1), C = 0.1 (1 + 1/(10 s)) = (s + 0.1)/(10 s): C S = 1/(1/C + G) -> 1/G(0) =
  // 1 as w -> 0+, its supremum (NumPy, 400001 points over 1e-8..1e8 rad/s: at most 1 - 6e-13
  // at finite w). The grid's lowest point is 5e-5 short of it.
  const TransferFunction plant({1.0}, {1.0, 1.0});
  const TransferFunction controller({1.0, 0.1}, {10.0, 0.0});
  const LoopAnalysis a = AnalyzeLoop(Series(controller, plant), controller);
  ASSERT_TRUE(a.peaks.Mks.has_value());
  EXPECT_NEAR(*a.peaks.Mks, 1.0, 1e-12);
  EXPECT_EQ(a.peaks.Mks_frequency_rad_per_s, 0.0);
}

TEST(AnalyzeLoop, MksOfABiproperDelayedLoopIncludesItsLimitCircle) {
  // G = (s + 0.5)/(s + 1) e^(-0.1 s), C = 0.5: |L| rises to 0.5 and L then circles at that
  // radius, so |C S| = 0.5/|1 + L| comes back towards 0.5/(1 - 0.5) = 1 again and again and
  // stays below it at every finite w (|L| < 0.5 there).
  const TransferFunction plant({1.0, 0.5}, {1.0, 1.0}, 0.1);
  const TransferFunction controller({0.5}, {1.0});
  const LoopAnalysis a = AnalyzeLoop(Series(controller, plant), controller);
  ASSERT_TRUE(a.peaks.Mks.has_value());
  EXPECT_NEAR(*a.peaks.Mks, 1.0, 1e-12);
  EXPECT_TRUE(std::isinf(*a.peaks.Mks_frequency_rad_per_s));
  // Without the controller there is no Mks.
  EXPECT_FALSE(AnalyzeLoop(plant).peaks.Mks.has_value());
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
