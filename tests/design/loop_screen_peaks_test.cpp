// The screen with a measurement filter, and its Mt and Mks, against the loop analysis
// (analysis/loop_analysis.h, an independent search on its own grid): random controllers of
// each filter order on plants of each kind, continuous and sampled.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "identune/analysis/loop_analysis.h"
#include "identune/analysis/random.h"
#include "identune/design/loop_screen.h"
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

void ExpectPeaksAgree(const Plant& p, LoopScreen::Loop loop, int order, double Ts) {
  constexpr double kN = 10.0;
  LoopScreen::Form form;
  form.filter_order = order;
  form.N = kN;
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
    PidGains gains(Kp, Ti, Td, 1.0, kN);
    if (order != 0) gains = gains.WithFilter({order, Tf});
    const LoopScreen::Verdict v = screen.Check(Kp, Ti, Td, Tf);
    const TransferFunction C = gains.Feedback();
    const analysis::LoopAnalysis a =
        loop == LoopScreen::Loop::kContinuous
            ? analysis::AnalyzeLoop(analysis::Series(C, p.g), C)
            : analysis::AnalyzeSampledLoop(analysis::SampledPlant(p.g, Ts),
                                           DiscreteFeedback(Discretize(gains, Ts)));
    std::ostringstream what;
    what.precision(17);
    what << p.name << (loop == LoopScreen::Loop::kSampled ? " sampled" : " continuous")
         << " filter " << order << ": Kp " << Kp << " Ti " << Ti << " Td " << Td << " Tf " << Tf;
    ASSERT_EQ(v.stable, a.nyquist.stable) << what.str();
    // Peaks are compared where a tuner's limits lie (Ms < 5; AgreesWithTheLoopAnalysis...
    // covers Ms up to the stability edge without a filter).
    if (!v.stable) continue;
    ++stable;
    if (a.peaks.Ms >= 5.0) continue;
    ASSERT_TRUE(a.peaks.Mks.has_value());
    // The two refine each peak by golden-section search on their own grids: 1e-6 relative
    // (AgreesWithTheLoopAnalysis's tolerance for Ms), widened as Ms^2/4 towards the
    // stability edge, where the peaks sharpen. A plant of relative degree 1 with a deadtime keeps
    // |L| up to high frequencies, where the deadtime's ripples in |S|, |T| and |C S| are narrower
    // than either grid's steps: there both sample the ripples' tops, to 1 %.
    const double relative = p.ripples ? 1e-2 : 1e-6 * std::max(1.0, a.peaks.Ms * a.peaks.Ms / 4.0);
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

TEST(LoopScreenPeaks, RefusesAnInvalidForm) {
  const Plant& p = kPlants[0];
  LoopScreen::Form form;
  form.filter_order = 3;
  EXPECT_THROW(LoopScreen(p.g, LoopScreen::Loop::kContinuous, p.range, form, 0.001), InvalidInput);
  form.filter_order = 2;
  form.tf_min = 0.0;
  EXPECT_THROW(LoopScreen(p.g, LoopScreen::Loop::kContinuous, p.range, form, 0.001), InvalidInput);
}

}  // namespace screen_peaks_test
}  // namespace identune::design
