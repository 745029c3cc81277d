// Margins and peaks where loop analysis is easy to get wrong: deadtimes from 1e-3 to 1e3
// time constants, an integrating plant, and lightly damped poles; each checked against a
// closed form or an independent dense evaluation made here.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>

#include "identune/analysis/loop_analysis.h"

namespace identune::analysis {
namespace {

constexpr double kPi = std::numbers::pi;

double Wrap180(double degrees) {
  double wrapped = std::fmod(degrees + 180.0, 360.0);
  if (wrapped <= 0.0) wrapped += 360.0;
  return wrapped - 180.0;
}

TEST(LoopRobustness, FirstOrderWithDeadtimeFrom1e3To1e3TimeConstants) {
  // L = 2 e^(-theta s)/(s + 1): |L| = 1 at wc = sqrt(3) for every theta, and
  // PM = 180 - atan(wc) - wc theta [deg], wrapped to (-180, 180].
  for (const double theta : {1e-3, 1e-2, 1e-1, 1.0, 10.0, 100.0, 1e3}) {
    const LoopAnalysis a = AnalyzeLoop(TransferFunction({2.0}, {1.0, 1.0}, theta));
    const double wc = std::sqrt(3.0);
    const double pm = Wrap180(180.0 - (std::atan(wc) + wc * theta) * 180.0 / kPi);
    ASSERT_EQ(a.margins.gain_crossings.size(), 1u) << theta;
    EXPECT_NEAR(a.margins.gain_crossings[0].frequency_rad_per_s, wc, 1e-6 * wc) << theta;
    EXPECT_NEAR(a.margins.gain_crossings[0].phase_margin_deg, pm, 1e-6 * std::max(1.0, std::abs(pm)))
        << theta;
    // The first phase crossover solves atan(w) + w theta = pi (bisection here); its gain
    // margin is sqrt(1 + w^2)/2.
    double lo = 0.0, hi = kPi / theta + 10.0;
    for (int i = 0; i < 200; ++i) {
      const double m = 0.5 * (lo + hi);
      (std::atan(m) + m * theta < kPi ? lo : hi) = m;
    }
    ASSERT_FALSE(a.margins.phase_crossings.empty()) << theta;
    EXPECT_NEAR(a.margins.phase_crossings[0].frequency_rad_per_s, lo, 1e-6 * lo) << theta;
    EXPECT_NEAR(a.margins.phase_crossings[0].gain_margin, std::sqrt(1 + lo * lo) / 2,
                1e-6 * std::sqrt(1 + lo * lo) / 2)
        << theta;
    // Closed loop: stable exactly when the phase margin is positive (one gain crossing).
    EXPECT_EQ(a.nyquist.stable, pm > 0.0) << theta;
  }
}

TEST(LoopRobustness, IntegratingPlantWithDeadtime) {
  // L = K e^(-theta s)/s: wc = K, PM = 90 - K theta [deg of rad], w180 = pi/(2 theta),
  // GM = pi/(2 K theta), delay margin = PM[rad]/wc.
  const double K = 3.0, theta = 0.2;
  const LoopAnalysis a = AnalyzeLoop(TransferFunction({K}, {1.0, 0.0}, theta));
  const double pm_rad = kPi / 2 - K * theta;
  EXPECT_NEAR(*a.margins.phase_margin_deg, pm_rad * 180 / kPi, 1e-6);
  EXPECT_NEAR(*a.margins.gain_crossover_rad_per_s, K, 1e-9);
  EXPECT_NEAR(*a.margins.gain_margin, kPi / (2 * K * theta), 1e-9);
  EXPECT_NEAR(*a.margins.delay_margin_s, pm_rad / K, 1e-9);
  EXPECT_TRUE(a.nyquist.stable);
}

TEST(LoopRobustness, LightlyDampedPolesMsMatchesADenseScan) {
  // zeta = 0.01: a resonance 1 % wide; Ms from a 2e6-point scan across it and a coarse
  // global scan (the peak error of the scan is far below 1e-6).
  const double wn = 10.0, zeta = 0.01, K = 0.3, theta = 0.05;
  const TransferFunction L({K * wn * wn}, {1.0, 2 * zeta * wn, wn * wn}, theta);
  const LoopAnalysis a = AnalyzeLoop(L);
  double ms = 0.0;
  auto s = [&](double w) { return 1.0 / std::abs(1.0 + L.Evaluate({0.0, w})); };
  for (int i = 0; i <= 2000000; ++i) ms = std::max(ms, s(wn * (0.8 + 0.4 * i / 2e6)));
  for (int i = 0; i <= 200000; ++i) ms = std::max(ms, s(1e-3 * std::pow(1e7, i / 2e5)));
  EXPECT_NEAR(a.peaks.Ms, ms, 1e-6 * ms);
  EXPECT_GE(a.peaks.Ms, ms * (1 - 1e-12));  // the refined peak is at least the scan's
}

}  // namespace
}  // namespace identune::analysis
