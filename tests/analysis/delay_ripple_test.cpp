// The deadtime's ripple (analysis/delay_ripple.h): its tops found beneath the envelope, and
// the loop analysis's peaks exact where its grid samples the ripple too sparsely, against
// dense scans of C(jw) and G(jw) evaluated directly.
#include "identune/analysis/delay_ripple.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "identune/analysis/loop_analysis.h"
#include "identune/analysis/transfer_function.h"

namespace identune::analysis {
namespace delay_ripple_test {

// L = a(w) e^(-j w theta), |L| = a peaking at 0.3 at 1000 rad/s and falling slowly either
// side: |S| = 1/|1 + L| meets its envelope 1/(1 - a) where arg L = pi, w theta = pi (2 k + 1),
// so its highest top lies at the alignment nearest 1000 rad/s (989.6), which RippleTop finds
// from any start within a period, and beneath the envelope's peak 1/(1 - 0.3).
TEST(RippleTop, FindsTheTopBeneathTheEnvelopesPeakFromAnyStart) {
  constexpr double kTheta = 0.2;
  const auto magnitude = [](double w) {
    const double x = std::log(w / 1000.0);
    return 0.3 * std::exp(-4.0 * x * x);
  };
  const auto loop = [&](double w) { return std::polar(magnitude(w), -w * kTheta); };
  const auto m = [&](double w) { return 1.0 / std::abs(1.0 + loop(w)); };
  const auto envelope = [&](double w) { return RippleEnvelope(1.0, magnitude(w)); };
  const double period = 2.0 * std::numbers::pi / kTheta;
  const double aligned = 63.0 * std::numbers::pi / kTheta;  // 989.6 rad/s
  for (const double w0 : {1000.0, 1000.0 - 0.4 * period, 1000.0 + 0.4 * period}) {
    const RipplePeak top = RippleTop(m, envelope, loop, w0, kTheta, 1.0, 1e-13);
    EXPECT_NEAR(top.frequency_rad_per_s, aligned, 0.01 * period) << w0;
    EXPECT_NEAR(top.value, m(top.frequency_rad_per_s), 1e-15);
    EXPECT_GE(top.value, m(aligned)) << w0;
    EXPECT_LT(top.value, 1.0 / (1.0 - 0.3)) << w0;
  }
  // A floor above every top: none is returned.
  EXPECT_EQ(RippleTop(m, envelope, loop, 1000.0, kTheta, 2.0, 1e-13).value, 2.0);
}

TEST(RippleUnresolved, CountsPointsPerPeriod) {
  // theta 0.2 s: a period of 31.4 rad/s; two steps of 1.9 rad/s are under an eighth of it.
  EXPECT_FALSE(RippleUnresolved(100.0, 103.8, 0.2));
  EXPECT_TRUE(RippleUnresolved(100.0, 104.0, 0.2));
  EXPECT_EQ(RippleEnvelope(2.0, 0.5), 4.0);
  EXPECT_EQ(RippleEnvelope(2.0, 1.0), HUGE_VAL);
}

// The largest of m over [lo, hi] on a linear grid of `points`: a lower bound of the
// supremum, within (theta step)^2/8 of it relative to the ripple's depth.
template <typename M>
double DenseMax(const M& m, double lo, double hi, int points) {
  double best = 0.0;
  for (int k = 0; k <= points; ++k) best = std::max(best, m(lo + (hi - lo) * k / points));
  return best;
}

// A refined PID (N = 10) on a delayed first-order plant: |C S| peaks on the deadtime's ripple
// at 136 rad/s (w theta = 27), above both C's limit Kp (1 + N) and every value on the
// analysis's grid (60 points per decade: five per ripple there).
TEST(AnalyzeLoop, MksOnTheDeadtimesRippleMatchesADenseScan) {
  const TransferFunction plant({2.0}, {0.5, 1.0}, 0.2);
  const double Kp = 0.90918101839096077, Ti = 1.3712611523942391, Td = 0.12949441766943709;
  const double N = 10.0;
  const TransferFunction C({Kp * Ti * (Td / N + Td), Kp * (Ti + Td / N), Kp},
                           {Ti * Td / N, Ti, 0.0});
  const LoopAnalysis a = AnalyzeLoop(Series(C, plant), C);
  ASSERT_TRUE(a.peaks.Mks.has_value());
  const auto noise = [&](double w) {
    const std::complex<double> c = C.Evaluate({0.0, w});
    return std::abs(c / (1.0 + c * plant.Evaluate({0.0, w})));
  };
  const double dense = DenseMax(noise, 100.0, 200.0, 1000000);
  EXPECT_GT(dense, Kp * (1.0 + N) * 1.1);
  EXPECT_GE(*a.peaks.Mks, dense * (1.0 - 1e-12));
  EXPECT_LE(*a.peaks.Mks, dense * (1.0 + 1e-9));
  EXPECT_NEAR(a.peaks.Mks_frequency_rad_per_s.value_or(0.0), 135.9067, 1e-3);
}

}  // namespace delay_ripple_test
}  // namespace identune::analysis
