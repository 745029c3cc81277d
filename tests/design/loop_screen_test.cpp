#include "identune/design/loop_screen.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "identune/analysis/error.h"
#include "identune/analysis/loop_analysis.h"
#include "identune/analysis/random.h"
#include "identune/design/refined_pid.h"

namespace identune::design {
namespace {

using analysis::TransferFunction;

struct Case {
  const char* name;
  TransferFunction plant;
  LoopScreen::Range range;
};

// Random controllers over each plant's box, screened and analysed independently
// (analysis/loop_analysis.h): the stability verdicts must agree and Ms to 1e-7 relative.
void ExpectAgreement(const Case& c, LoopScreen::Loop loop, double Ts, int stable_needed) {
  const double N = 10.0;
  const LoopScreen screen(c.plant, loop, c.range, N, Ts);
  analysis::Random random(7);
  int stable = 0, unstable = 0;
  for (int trial = 0; trial < 120; ++trial) {
    const double Kp = c.range.kp_max * random.Uniform();
    const double Ti = c.range.ti_max * (0.02 + 0.98 * random.Uniform());
    const double Td = c.range.td_max * random.Uniform();
    const PidGains gains(Kp, Ti, Td, 1.0, N);
    const LoopScreen::Verdict v = screen.Check(Kp, Ti, Td);
    const analysis::LoopAnalysis a =
        loop == LoopScreen::Loop::kContinuous
            ? analysis::AnalyzeLoop(analysis::Series(gains.Feedback(), c.plant))
            : analysis::AnalyzeSampledLoop(analysis::SampledPlant(c.plant, Ts),
                                           DiscreteFeedback(Discretize(gains, Ts)));
    ASSERT_EQ(v.stable, a.nyquist.stable) << c.name << " Kp " << Kp << " Ti " << Ti << " Td " << Td;
    (v.stable ? stable : unstable)++;
    if (v.stable) {
      EXPECT_NEAR(v.Ms, a.peaks.Ms, 1e-7 * a.peaks.Ms)
          << c.name << " Kp " << Kp << " Ti " << Ti << " Td " << Td;
    }
  }
  EXPECT_GE(stable, stable_needed) << c.name;
  EXPECT_GE(unstable, 10) << c.name << " stable " << stable;  // both verdicts were exercised
}

const Case kPaperCase{
    "paper Eq. 19", TransferFunction({1778}, {1, 81.15, 1813}, 0.0188), {3.09, 0.1, 0.1}};
const Case kFirstOrder{"first order", TransferFunction({2.0}, {0.5, 1.0}, 0.2), {5.0, 2.0, 0.5}};
const Case kIntegrating{
    "integrating", TransferFunction({1.0}, {1.0, 1.0, 0.0}, 0.1), {30.0, 5.0, 2.0}};
const Case kUnstable{"unstable", TransferFunction({1.0}, {1.0, -1.0}, 0.05), {20.0, 5.0, 0.3}};
// A zero: G(inf) = 0.5, so |L(inf)| = 0.5 Kp (1 + N) reaches 1 inside the box (neutral
// loops, which both must call unstable).
const Case kBiproper{"biproper", TransferFunction({0.5, 1.0}, {1.0, 1.0}, 0.1), {0.4, 2.0, 0.5}};

TEST(LoopScreen, AgreesWithTheLoopAnalysisOnTheContinuousLoop) {
  for (const Case& c : {kPaperCase, kFirstOrder, kIntegrating, kUnstable, kBiproper}) {
    ExpectAgreement(c, LoopScreen::Loop::kContinuous, 0.001, 20);
  }
}

TEST(LoopScreen, AgreesWithTheLoopAnalysisOnTheSampledLoop) {
  for (const Case& c : {kPaperCase, kFirstOrder, kUnstable}) {
    ExpectAgreement(c, LoopScreen::Loop::kSampled, 0.002, 20);
  }
}

TEST(LoopScreen, PaperTable3LoopHasTheAnalysedMs) {
  // Ms of the paper's own controller (Table 3) on Eq. 19, from the screen.
  const LoopScreen screen(kPaperCase.plant, LoopScreen::Loop::kContinuous, {3.09, 0.6, 0.1}, 10.0,
                          0.001);
  const LoopScreen::Verdict v = screen.Check(1.5396, 0.5203, 0.01808);
  const PidGains paper(1.5396, 0.5203, 0.01808, 1.6685, 10.0);
  const analysis::LoopAnalysis a =
      analysis::AnalyzeLoop(analysis::Series(paper.Feedback(), kPaperCase.plant));
  EXPECT_TRUE(v.stable);
  // 2.3597 by the 2-million-point scan of tests/analysis/loop_analysis_test.cpp
  // (PaperTable3LoopMsMatchesADenseScan), an independent calculation.
  EXPECT_NEAR(v.Ms, 2.3597, 1e-4);
  EXPECT_NEAR(v.Ms, a.peaks.Ms, 1e-9 * a.peaks.Ms);
  EXPECT_NEAR(v.Ms_frequency_rad_per_s, a.peaks.Ms_frequency_rad_per_s, 1e-3);
}

TEST(LoopScreen, RejectsAnInvalidRangeAndImaginaryAxisPoles) {
  EXPECT_THAT(
      [] {
        LoopScreen(kPaperCase.plant, LoopScreen::Loop::kContinuous, {0.0, 1.0, 1.0}, 10, 1e-3);
      },
      ::testing::ThrowsMessage<InvalidInput>(::testing::HasSubstr("screen range")));
  EXPECT_THAT(
      [] {
        LoopScreen(TransferFunction({1.0}, {1.0, 0.0, 4.0}), LoopScreen::Loop::kContinuous,
                   {1.0, 1.0, 1.0}, 10, 1e-3);
      },
      ::testing::ThrowsMessage<InvalidInput>(::testing::HasSubstr("imaginary axis")));
}

}  // namespace
}  // namespace identune::design
