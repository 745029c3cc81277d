// The screen with a measurement filter, and its Mt and Mks, against the loop analysis
// (analysis/loop_analysis.h, an independent search on its own grid): random controllers of
// each filter order on plants of each kind, continuous and sampled.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <sstream>
#include <string>

#include "identune/analysis/loop_analysis.h"
#include "identune/analysis/random.h"
#include "identune/design/loop_screen.h"
#include "identune/design/pid_tuner.h"
#include "identune/design/refined_pid.h"

namespace identune::design {
namespace screen_peaks_test {

using analysis::TransferFunction;

struct Plant {
  const char* name;
  TransferFunction g;
  LoopScreen::Range range;
  bool ripples = false;  // relative degree 1 with a deadtime (see the tolerance)
};

double LogUniform(analysis::Random& random, double lo, double hi) {
  return lo * std::pow(hi / lo, random.Uniform());
}

// tune_N (order 0): each controller with its own N, drawn in (kTunedNMin, kTunedNMax).
void ExpectPeaksAgree(const Plant& p, LoopScreen::Loop loop, int order, double Ts,
                      bool tune_N = false) {
  constexpr double kN = 10.0;
  LoopScreen::Form form;
  form.filter_order = order;
  form.N = tune_N ? kTunedNMax : kN;
  form.tune_N = tune_N;
  form.tf_min = Ts;
  form.mt = true;
  form.mks = true;
  const LoopScreen screen(p.g, loop, p.range, form, Ts);
  analysis::Random random(11 + static_cast<std::uint64_t>(order));
  int stable = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const double Kp = p.range.kp_max * LogUniform(random, 0.02, 1.0);
    const double Ti = p.range.ti_max * LogUniform(random, 0.05, 1.0);
    const double Td = p.range.td_max * random.Uniform();
    const double Tf = order == 0 ? 0.0 : LogUniform(random, Ts, p.range.td_max);
    const double N = tune_N ? LogUniform(random, kTunedNMin, kTunedNMax) : kN;
    PidGains gains(Kp, Ti, Td, 1.0, N);
    if (order != 0) gains = gains.WithFilter({order, Tf});
    const LoopScreen::Verdict v = screen.Check(Kp, Ti, Td, tune_N ? N : Tf);
    const TransferFunction C = gains.Feedback();
    const analysis::LoopAnalysis a =
        loop == LoopScreen::Loop::kContinuous
            ? analysis::AnalyzeLoop(analysis::Series(C, p.g), C)
            : analysis::AnalyzeSampledLoop(analysis::SampledPlant(p.g, Ts),
                                           DiscreteFeedback(Discretize(gains, Ts)));
    std::ostringstream what;
    what.precision(17);
    what << p.name << (loop == LoopScreen::Loop::kSampled ? " sampled" : " continuous")
         << " filter " << order << (tune_N ? " N " + std::to_string(gains.N()) : "") << ": Kp "
         << Kp << " Ti " << Ti << " Td " << Td << " Tf " << Tf;
    ASSERT_EQ(v.stable, a.nyquist.stable) << what.str();
    // Peaks are compared where a tuner's limits lie (Ms < 5; AgreesWithTheLoopAnalysis...
    // covers Ms up to the stability edge without a filter).
    if (!v.stable) continue;
    ++stable;
    if (a.peaks.Ms >= 5.0) continue;
    ASSERT_TRUE(a.peaks.Mks.has_value());
    // The two refine each peak by golden-section search on their own grids: 1e-6 relative
    // (AgreesWithTheLoopAnalysis's tolerance for Ms), widened as Ms^2/4 towards the
    // stability edge, where the peaks sharpen. A plant of relative degree 1 with a deadtime
    // keeps |L| up to high frequencies, where the deadtime's ripples in |S|, |T| and |C S|
    // outgrow the grids' steps: both then search the ripples' tops beneath their envelope
    // (analysis/delay_ripple.h), but each grid ends where |L| < 1e-3 (the screen's for the
    // largest controller, the analysis's for this one), and beyond it a ripple can still lift
    // |C S| = |C|/|1 + L| above its limit by up to |L|/(1 - |L|): 1e-3 relative there (it was
    // 1 % before the ripple search).
    const double relative = p.ripples ? 1e-3 : 1e-6 * std::max(1.0, a.peaks.Ms * a.peaks.Ms / 4.0);
    const auto tolerance = [&](double m) { return relative * m; };
    EXPECT_NEAR(v.Ms, a.peaks.Ms, tolerance(a.peaks.Ms)) << what.str();
    EXPECT_NEAR(v.Mt, a.peaks.Mt, tolerance(a.peaks.Mt)) << what.str();
    EXPECT_NEAR(v.Mks, *a.peaks.Mks, tolerance(*a.peaks.Mks)) << what.str();
  }
  EXPECT_GE(stable, 10) << p.name << " filter " << order;
}

const Plant kPlants[] = {
    {"paper Eq. 19", TransferFunction({1778}, {1, 81.15, 1813}, 0.0188), {3.09, 0.1, 0.1}},
    {"first order", TransferFunction({2.0}, {0.5, 1.0}, 0.2), {5.0, 2.0, 0.5}, true},
    {"integrating", TransferFunction({1.0}, {1.0, 1.0, 0.0}, 0.1), {30.0, 5.0, 2.0}},
    {"unstable", TransferFunction({1.0}, {1.0, -1.0}, 0.05), {20.0, 5.0, 0.3}, true},
};

TEST(LoopScreenPeaks, MtAndMksAgreeWithTheLoopAnalysisForEveryFilter) {
  for (const Plant& p : kPlants) {
    for (const int order : {0, 1, 2}) {
      ExpectPeaksAgree(p, LoopScreen::Loop::kContinuous, order, 0.001);
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
}

TEST(LoopScreenPeaks, MtAndMksAgreeWithTheSampledLoopAnalysisForEveryFilter) {
  for (const Plant& p : kPlants) {
    for (const int order : {0, 1, 2}) {
      ExpectPeaksAgree(p, LoopScreen::Loop::kSampled, order, p.g.delay_s() / 8.0);
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
}

// With the tuner's limits the screen may end its scan at the first grid value past one:
// every candidate must still pass or fail exactly as the full check says, a passing one
// with the full verdict's Ms, and an ended one with a lower bound of the value that
// failed (above its limit, at most the full value).
TEST(LoopScreenPeaks, LimitsEndTheScanWithoutChangingAVerdict) {
  const Plant& p = kPlants[0];
  LoopScreen::Form form;
  form.filter_order = 2;
  form.tf_min = 0.001;
  form.mt = true;
  form.mks = true;
  const LoopScreen screen(p.g, LoopScreen::Loop::kContinuous, p.range, form, 0.001);
  const LoopScreen::Limits limits{1.4, 1.3, 5.0};
  const auto passes = [&](const LoopScreen::Verdict& v) {
    return v.stable && v.Ms <= limits.ms && v.Mt <= limits.mt && v.Mks <= limits.mks;
  };
  analysis::Random random(5);
  int passed = 0, ended = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const double Kp = p.range.kp_max * LogUniform(random, 0.02, 1.0);
    const double Ti = p.range.ti_max * LogUniform(random, 0.05, 1.0);
    const double Td = p.range.td_max * random.Uniform();
    const double Tf = LogUniform(random, 0.001, p.range.td_max);
    const LoopScreen::Verdict full = screen.Check(Kp, Ti, Td, Tf);
    const LoopScreen::Verdict v = screen.Check(Kp, Ti, Td, Tf, &limits);
    ASSERT_EQ(passes(v), passes(full)) << trial;
    if (passes(full)) {
      ++passed;
      // Ms as the full check's; Mt and Mks may keep a grid value below the limit that the
      // full check refines (Check: a peak whose ceiling cannot reach the limit stands).
      EXPECT_EQ(v.Ms, full.Ms);
      EXPECT_LE(v.Mt, full.Mt * (1.0 + 1e-12));
      EXPECT_LE(v.Mks, full.Mks * (1.0 + 1e-12));
      continue;
    }
    if (v.stable || !full.stable) continue;  // not ended early
    ++ended;
    const bool by_ms = v.Ms > limits.ms, by_mt = v.Mt > limits.mt, by_mks = v.Mks > limits.mks;
    ASSERT_TRUE(by_ms || by_mt || by_mks) << trial;
    if (by_ms) EXPECT_LE(v.Ms, full.Ms) << trial;
    if (by_mt) EXPECT_LE(v.Mt, full.Mt * (1.0 + 1e-12)) << trial;
    if (by_mks) EXPECT_LE(v.Mks, full.Mks * (1.0 + 1e-12)) << trial;
  }
  EXPECT_GE(passed, 10);
  EXPECT_GE(ended, 50);
}

// A tuned N: the grid reaches past every N the box allows (up to Form::N, the largest), so
// the peaks of controllers with N from 2 to 100 agree as with a fixed N.
TEST(LoopScreenPeaks, MtAndMksAgreeWithTheLoopAnalysisForATunedN) {
  for (const Plant& p : kPlants) {
    ExpectPeaksAgree(p, LoopScreen::Loop::kContinuous, 0, 0.001, true);
    if (::testing::Test::HasFatalFailure()) return;
    ExpectPeaksAgree(p, LoopScreen::Loop::kSampled, 0, p.g.delay_s() / 8.0, true);
    if (::testing::Test::HasFatalFailure()) return;
  }
}

// A refined PID on a delayed first-order plant whose |C S| peaks on the deadtime's ripple at
// 136 rad/s, above C's limit Kp (1 + N): the screen (ten grid points per ripple there, its
// largest beside a lower top) finds the top, as a dense scan of C(jw) and G(jw) does; it
// read 0.4 % low before it searched the ripple's tops. With the tuner's limit just below
// the top the candidate fails, just above it passes.
TEST(LoopScreenPeaks, MksOnTheDeadtimesRippleMatchesADenseScan) {
  const TransferFunction plant({2.0}, {0.5, 1.0}, 0.2);
  const double Kp = 0.90918101839096077, Ti = 1.3712611523942391, Td = 0.12949441766943709;
  LoopScreen::Form form;
  form.mt = true;
  form.mks = true;
  const LoopScreen screen(plant, LoopScreen::Loop::kContinuous, {5.0, 2.0, 0.5}, form, 0.001);
  const PidGains gains(Kp, Ti, Td, 1.0, 10.0);
  const TransferFunction C = gains.Feedback();
  double dense = 0.0;
  for (int k = 0; k <= 1000000; ++k) {
    const double w = 100.0 + 100.0 * k / 1e6;
    const std::complex<double> c = C.Evaluate({0.0, w});
    dense = std::max(dense, std::abs(c / (1.0 + c * plant.Evaluate({0.0, w}))));
  }
  ASSERT_GT(dense, Kp * 11.0 * 1.1);
  const LoopScreen::Verdict v = screen.Check(Kp, Ti, Td);
  ASSERT_TRUE(v.stable);
  EXPECT_GE(v.Mks, dense * (1.0 - 1e-12));
  EXPECT_LE(v.Mks, dense * (1.0 + 1e-9));
  const LoopScreen::Limits below{HUGE_VAL, HUGE_VAL, dense * (1.0 - 1e-6)};
  const LoopScreen::Limits above{HUGE_VAL, HUGE_VAL, dense * (1.0 + 1e-6)};
  EXPECT_GT(screen.Check(Kp, Ti, Td, 0.0, &below).Mks, below.mks);
  EXPECT_LE(screen.Check(Kp, Ti, Td, 0.0, &above).Mks, above.mks);
}

TEST(LoopScreenPeaks, RefusesAnInvalidForm) {
  const Plant& p = kPlants[0];
  LoopScreen::Form form;
  form.filter_order = 3;
  EXPECT_THROW(LoopScreen(p.g, LoopScreen::Loop::kContinuous, p.range, form, 0.001), InvalidInput);
  form.filter_order = 2;
  form.tf_min = 0.0;
  EXPECT_THROW(LoopScreen(p.g, LoopScreen::Loop::kContinuous, p.range, form, 0.001), InvalidInput);
  form.tf_min = 0.001;
  form.tune_N = true;  // N does not act with a measurement filter
  EXPECT_THROW(LoopScreen(p.g, LoopScreen::Loop::kContinuous, p.range, form, 0.001), InvalidInput);
  form.filter_order = 0;
  form.N = 0.0;  // a tuned N needs its largest
  EXPECT_THROW(LoopScreen(p.g, LoopScreen::Loop::kContinuous, p.range, form, 0.001), InvalidInput);
}

}  // namespace screen_peaks_test
}  // namespace identune::design
