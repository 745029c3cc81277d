// The loop topology shared by AnalyzeLoop and the tuner's screen (nyquist_winding.h), and
// the four loop results it makes right: a zero at the origin, the limit |S| -> 1, the
// listed phase crossings, and biproper loops with and without deadtime.
#include "identune/analysis/nyquist_winding.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>
#include <vector>

#include "identune/analysis/loop_analysis.h"

namespace identune::analysis {
namespace {

// Roots with a positive real part of a polynomial (descending powers), by the eigenvalues
// of its companion matrix: independent of TransferFunction::Poles.
int RightHalfPlaneRoots(const std::vector<double>& p) {
  const int n = static_cast<int>(p.size()) - 1;
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < n; ++j) companion(0, j) = -p[static_cast<std::size_t>(j) + 1] / p[0];
  for (int i = 1; i < n; ++i) companion(i, i - 1) = 1.0;
  const Eigen::VectorXcd roots = companion.eigenvalues();
  int count = 0;
  for (Eigen::Index i = 0; i < roots.size(); ++i) count += roots(i).real() > 0.0 ? 1 : 0;
  return count;
}

TEST(FindRoots, CountsExactAndNearRootsAtTheOriginApart) {
  const PolynomialRoots r = FindRoots({1.0, 6.0, 5.0, 0.0, 0.0});  // s^2 (s + 1)(s + 5)
  EXPECT_EQ(r.at_origin, 2);
  ASSERT_EQ(r.others.size(), 2u);
  EXPECT_NEAR(std::abs(r.others[0] * r.others[1]), 5.0, 1e-12);
}

TEST(AnalyzeLoop, ZeroAtTheOriginNeedsNoIndentation) {
  // L = 3 (0.02 s^3 - 0.1 s)/(s^4 + s^3 + s^2 + 0.25 s + 0.04): the closed-loop poles are
  // the roots of s^4 + 1.06 s^3 + s^2 - 0.05 s + 0.04, two of them in the right half plane.
  const TransferFunction L({0.06, 0.0, -0.3, 0.0}, {1.0, 1.0, 1.0, 0.25, 0.04});
  ASSERT_EQ(RightHalfPlaneRoots({1.0, 1.06, 1.0, -0.05, 0.04}), 2);
  const LoopAnalysis a = AnalyzeLoop(L);
  EXPECT_EQ(a.nyquist.open_loop_rhp_poles, 0);
  EXPECT_EQ(a.nyquist.closed_loop_rhp_poles, 2);
  EXPECT_FALSE(a.nyquist.stable);
}

TEST(AnalyzeLoop, NyquistVerdictMatchesClosedLoopPolesForRandomRationalLoops) {
  // den + num's right-half-plane roots against Z = P + N, for loops with integrators,
  // zeros at the origin and unstable poles (seeded, 200 loops).
  std::uint64_t state = 12345;
  const auto uniform = [&state] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  int unstable = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> den = {1.0}, num;
    for (int k = 0; k < 4; ++k) den.push_back(4.0 * uniform() - 1.0);
    for (int k = 0; k < 3; ++k) num.push_back(6.0 * uniform() - 3.0);
    if (trial % 3 == 0) den.back() = 0.0;  // an integrator
    if (trial % 3 == 1) num.back() = 0.0;  // a zero at the origin
    bool on_axis = false;
    for (const auto& p : FindRoots(den).others) on_axis |= std::abs(p.real()) < 1e-6;
    if (on_axis) continue;
    std::vector<double> closed = den;
    for (std::size_t i = 0; i < num.size(); ++i)
      closed[closed.size() - 1 - i] += num[num.size() - 1 - i];
    const int rhp = RightHalfPlaneRoots(closed);
    bool marginal = false;
    for (const auto& p : FindRoots(closed).others) marginal |= std::abs(p.real()) < 1e-6;
    if (marginal || FindRoots(closed).at_origin > 0) continue;
    const LoopAnalysis a = AnalyzeLoop(TransferFunction(num, den));
    EXPECT_EQ(a.nyquist.closed_loop_rhp_poles, rhp) << "trial " << trial;
    unstable += rhp > 0 ? 1 : 0;
  }
  EXPECT_GE(unstable, 20);
}

TEST(AnalyzeLoop, MsOfAStrictlyProperLoopIncludesTheLimitOne) {
  // An integrating fourth-order loop, L = 0.5 (s + 1)^3/(s (s + 2)^3), whose phase stays
  // in (-90, -32) degrees: Re L > 0, so |S| < 1 at every finite frequency and -> 1 as
  // w -> inf; sup |S| = 1 exactly, at an infinite frequency.
  const TransferFunction L({0.5, 1.5, 1.5, 0.5}, {1.0, 6.0, 12.0, 8.0, 0.0});
  double dense = 0.0;
  for (int i = 0; i <= 100000; ++i) {
    const double w = std::pow(10.0, -3.0 + 7.0 * i / 100000.0);
    dense = std::max(dense, 1.0 / std::abs(1.0 + L.Evaluate({0.0, w})));
  }
  ASSERT_LT(dense, 1.0);
  const LoopAnalysis a = AnalyzeLoop(L);
  EXPECT_EQ(a.peaks.Ms, 1.0);
  EXPECT_TRUE(std::isinf(a.peaks.Ms_frequency_rad_per_s));
}

TEST(AnalyzeLoop, ListsEveryPhaseCrossingWithAGainMarginUpTo1000) {
  // L = 10 e^(-s)/(s + 1): arg L = -w - atan(w) crosses -180 + 360 k at the roots of
  // w + atan(w) = (2k + 1) pi, with gain margin sqrt(1 + w^2)/10; those up to 1000 are
  // listed, in order, and no other (solved independently by bisection).
  const TransferFunction L({10.0}, {1.0, 1.0}, 1.0);
  const LoopAnalysis a = AnalyzeLoop(L);
  std::vector<double> expected;
  for (int k = 0;; ++k) {
    double lo = 0.0, hi = (2 * k + 1) * std::numbers::pi;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (mid + std::atan(mid) < (2 * k + 1) * std::numbers::pi ? lo : hi) = mid;
    }
    if (std::sqrt(1.0 + lo * lo) / 10.0 > kLargestListedGainMargin) break;
    expected.push_back(lo);
  }
  ASSERT_EQ(a.margins.phase_crossings.size(), expected.size());
  EXPECT_GT(expected.size(), 1500u);
  for (std::size_t i = 0; i < expected.size(); i += 97) {
    EXPECT_NEAR(a.margins.phase_crossings[i].frequency_rad_per_s, expected[i], 1e-8 * expected[i]);
  }
  for (const PhaseCrossing& c : a.margins.phase_crossings) {
    EXPECT_LE(c.gain_margin, kLargestListedGainMargin);
  }
}

TEST(AnalyzeLoop, BiproperLoopWithoutDeadtimeHasItsMarginsAndVerdict) {
  // L = -4 (s + 1)/(s + 2): |L(inf)| = 4 with 1 + L(inf) = -3 < 0; the closed loop is
  // (s + 2) - 4 (s + 1) = -3 s - 2, its pole at -2/3: stable.
  const LoopAnalysis a = AnalyzeLoop(TransferFunction({-4.0, -4.0}, {1.0, 2.0}));
  EXPECT_TRUE(a.nyquist.stable);
  EXPECT_EQ(a.nyquist.closed_loop_rhp_poles, 0);
  // 4 (s - 1)/(s + 2): closed loop 5 s - 2, a pole at 0.4.
  const LoopAnalysis b = AnalyzeLoop(TransferFunction({4.0, -4.0}, {1.0, 2.0}));
  EXPECT_EQ(b.nyquist.closed_loop_rhp_poles, 1);
  // |S| = |(jw + 2)/(5 jw - 2)| rises from 1 at w = 0 to 1/5 ... its sup is at w = 0: 1.
  EXPECT_NEAR(b.peaks.Ms, 1.0, 1e-6);
}

TEST(AnalyzeLoop, PidWithIdealDerivativeAndDeadtimeHasMsIncludingTheHighFrequencyCircle) {
  // C = 1 + 1/s + 0.5 s on e^(-0.1 s)/(s + 1): L = (0.5 s^2 + s + 1)/(s^2 + s) e^(-0.1 s),
  // |L(inf)| = 0.5, so |S| keeps returning to 1/(1 - 0.5) = 2 at high frequency. A dense
  // scan far up the axis approaches that supremum from below.
  const TransferFunction L({0.5, 1.0, 1.0}, {1.0, 1.0, 0.0}, 0.1);
  const LoopAnalysis a = AnalyzeLoop(L);
  double dense = 0.0;
  for (int i = 0; i <= 400000; ++i) {
    const double w = 0.01 + i * 0.025;  // to 10^4 rad/s
    dense = std::max(dense, 1.0 / std::abs(1.0 + L.Evaluate({0.0, w})));
  }
  EXPECT_GE(a.peaks.Ms, dense - 1e-9);
  EXPECT_NEAR(a.peaks.Ms, 2.0, 1e-3);
  EXPECT_NEAR(*a.margins.gain_margin, 2.0, 1e-2);  // the crossings' limit 1/|L(inf)|
  EXPECT_TRUE(a.nyquist.stable);
  EXPECT_FALSE(a.nyquist.neutral);
}

TEST(AnalyzeLoop, BiproperDelayedLoopWithHighFrequencyGainOfOneOrMoreIsNeutral) {
  // C = 1 + 1/s + 1.5 s on the same plant: |L(inf)| = 1.5.
  const LoopAnalysis a = AnalyzeLoop(TransferFunction({1.5, 1.0, 1.0}, {1.0, 1.0, 0.0}, 0.1));
  EXPECT_TRUE(a.nyquist.neutral);
  EXPECT_FALSE(a.nyquist.stable);
  EXPECT_FALSE(a.margins.gain_margin.has_value());
  EXPECT_TRUE(std::isinf(a.peaks.Ms));
}

// A visit that returns false ends the scan there: no later grid value is computed or
// visited, and the turn is NaN (unsettled); one that always returns true changes nothing.
TEST(TurnAlongGrid, AVisitReturningFalseEndsTheScan) {
  const std::vector<double> w = {0.1, 0.2, 0.4, 0.8, 1.6};
  const auto f = [](double x) { return std::complex<double>(1.0, x); };
  int computed = 0;
  const auto on_grid = [&](std::size_t i) { return ++computed, f(w[i]); };
  std::vector<std::size_t> seen;
  const double ended = TurnAlongGrid(w, on_grid, f, [&](std::size_t i, std::complex<double>) {
    seen.push_back(i);
    return i < 2;
  });
  EXPECT_TRUE(std::isnan(ended));
  EXPECT_EQ(seen, (std::vector<std::size_t>{0, 1, 2}));
  EXPECT_EQ(computed, 3);
  const auto at_index = [&](std::size_t i) { return f(w[i]); };
  const double all =
      TurnAlongGrid(w, at_index, f, [](std::size_t, std::complex<double>) { return true; });
  EXPECT_DOUBLE_EQ(all, TurnAlongGrid(w, at_index, f));
  EXPECT_NEAR(all, std::atan(1.6) - std::atan(0.1), 1e-15);
}

TEST(ClockwiseEncirclements, CountsTheIndentationOfIntegratorsOnly) {
  // L = 2/s: 1 + L from -90 degrees at 0+ to 0 at infinity turns by +pi/2 along the axis;
  // with the indentation's -pi the total is 0: no encirclement (closed loop s + 2).
  EXPECT_EQ(ClockwiseEncirclements({0.0, -2e6}, 1e-6, 1, std::numbers::pi / 2.0, 1.0), 0);
  // L = -2/s (K0 < 0): 1 + L starts at +90 and ends at 0; 2 (-pi/2) - pi = -2 pi: one
  // clockwise encirclement (closed loop s - 2).
  EXPECT_EQ(ClockwiseEncirclements({0.0, 2e6}, 1e-6, 1, -std::numbers::pi / 2.0, 1.0), 1);
}

}  // namespace
}  // namespace identune::analysis
