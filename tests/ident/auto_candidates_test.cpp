// `auto` on recordings that look like real drives (tests/support/realistic_recording.h) and
// on the real recordings of ../shared/datasets/real: the recommended model is of the family
// that generated the data, its parameters within stated tolerances, and every fit bounded.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "identune/analysis/transfer_function.h"
#include "identune/ident/csv_reader.h"
#include "identune/ident/model_comparison.h"
#include "realistic_recording.h"
#include "synthetic_recording.h"
#include "support/real_recording.h"

namespace identune::ident {
namespace {

using identune::testing::RealisticRecording;

double ParameterOf(const ProcessFit& fit, const std::string& name) {
  for (const Parameter& p : fit.parameters) {
    if (p.name == name) return p.value;
  }
  ADD_FAILURE() << "no parameter " << name;
  return std::nan("");
}

Comparison FitAuto(const RealisticRecording& r) {
  const std::vector<IoData> data = {IoData::FromSamples(r.u, r.y, r.Ts)};
  return FitAndCompare(data, AutoCandidates(data, ComparisonOptions{}));
}

// Every candidate's work is bounded (process_fit.h): at most kMaxEvaluationsPerSolve + 1
// evaluations per solve, and a bounded number of solves (three initial-condition hypotheses
// of at most three starts each, two growing stages and the final one; the dead-zone fits
// count their own).
void ExpectBoundedWork(const Comparison& c) {
  for (const ModelAssessment& m : c.models) {
    EXPECT_LE(m.fit.evaluations,
              static_cast<std::size_t>(m.fit.solves) * (kMaxEvaluationsPerSolve + 1))
        << CandidateLabel(m);
    EXPECT_LE(m.fit.solves, 20) << CandidateLabel(m);
    EXPECT_GE(m.fit.solves, 1) << CandidateLabel(m);
  }
}

// The recommended model of `r`: its family and dead zone as generated; validation fit.
const ModelAssessment& ExpectFamily(const Comparison& c, const RealisticRecording& r,
                                    double min_validation_percent) {
  const ModelAssessment& best = c.models[c.selected_index];
  EXPECT_EQ(best.structure.Code(), r.family) << c.reason;
  EXPECT_EQ(best.deadzone != DeadZoneFit::kNone, r.dead_zone) << c.reason;
  EXPECT_EQ(best.fit.termination, FitTermination::kConvergence) << best.fit.message;
  EXPECT_GE(best.fit_validation_percent.value_or(0.0), min_validation_percent);
  ExpectBoundedWork(c);
  return best;
}

// Tolerances: the noise is coloured and the outputs quantised, so the standard deviations
// understate the error; a few percent on gains and lags, a sample or two on the deadtime.
TEST(AutoCandidates, FindsTheDeadZoneOfAStickyMotor) {
  const RealisticRecording r = identune::testing::DeadZoneMotor(1);
  const Comparison c = FitAuto(r);
  const ModelAssessment& best = ExpectFamily(c, r, 85.0);
  EXPECT_NEAR(ParameterOf(best.fit, "K"), r.truth[0], 0.03 * r.truth[0]);
  EXPECT_NEAR(ParameterOf(best.fit, "tau"), r.truth[1], 0.05 * r.truth[1]);
  EXPECT_NEAR(ParameterOf(best.fit, "delay_s"), r.truth[2], 2 * r.Ts);
  // The estimation part holds no level beyond the lower edge (-2.3 V; its negative levels
  // down to -2 V lie inside the zone): the upper edge within 0.1 V, the zone symmetric.
  EXPECT_NEAR(ParameterOf(best.fit, "c_hi"), r.c_hi, 0.1);
  EXPECT_DOUBLE_EQ(ParameterOf(best.fit, "c_lo"), -ParameterOf(best.fit, "c_hi"));
}

TEST(AutoCandidates, CallsAStablePlantUnderShortHoldsStable) {
  // 40-sample holds of the paper's plant: no hold settles, every one "ramps"; P2D all the same.
  const RealisticRecording r = identune::testing::ShortHoldStable(1);
  const Comparison c = FitAuto(r);
  const ModelAssessment& best = ExpectFamily(c, r, 95.0);
  EXPECT_NEAR(ParameterOf(best.fit, "a1"), r.truth[1], 0.05 * r.truth[1]);
  EXPECT_NEAR(ParameterOf(best.fit, "a0"), r.truth[2], 0.05 * r.truth[2]);
  EXPECT_NEAR(ParameterOf(best.fit, "delay_s"), r.truth[3], 2 * r.Ts);
}

TEST(AutoCandidates, KeepsThePaperPlantUnderLongHoldsSecondOrder) {
  const RealisticRecording r = identune::testing::LongHoldStable(1);
  const Comparison c = FitAuto(r);
  const ModelAssessment& best = ExpectFamily(c, r, 95.0);
  EXPECT_NEAR(ParameterOf(best.fit, "b0") / ParameterOf(best.fit, "a0"), r.truth[0] / r.truth[2],
              0.02 * r.truth[0] / r.truth[2]);
  EXPECT_NEAR(ParameterOf(best.fit, "a1"), r.truth[1], 0.05 * r.truth[1]);
}

TEST(AutoCandidates, FindsTheIntegratorOfABoundedPositionStaircase) {
  const RealisticRecording r = identune::testing::PositionStaircase(1);
  const Comparison c = FitAuto(r);
  const ModelAssessment& best = ExpectFamily(c, r, 95.0);
  EXPECT_NEAR(ParameterOf(best.fit, "K"), r.truth[0], 0.03 * r.truth[0]);
  EXPECT_NEAR(ParameterOf(best.fit, "tau"), r.truth[1], 0.1 * r.truth[1]);
  EXPECT_NEAR(ParameterOf(best.fit, "delay_s"), r.truth[2], 2 * r.Ts);
  EXPECT_NEAR(ParameterOf(best.fit, "u0"), r.truth[3], 0.01);
}

TEST(AutoCandidates, FindsTheIntegratorOfAClosedLoopPositionRecord) {
  // WARNING (process_fit.h): closed-loop data bias an output-error fit; with the dither the
  // family and the velocity gain come out all the same.
  const RealisticRecording r = identune::testing::ClosedLoopPosition(1);
  const Comparison c = FitAuto(r);
  const ModelAssessment& best = ExpectFamily(c, r, 95.0);
  EXPECT_NEAR(ParameterOf(best.fit, "K"), r.truth[0], 0.1 * r.truth[0]);
  EXPECT_NEAR(ParameterOf(best.fit, "u0"), r.truth[3], 0.02);
}

TEST(AutoCandidates, PicksTheOrderOfEachDriveOfAFleet) {
  for (const std::uint64_t seed : {1, 2}) {
    const RealisticRecording r = identune::testing::FleetDrive(seed);
    SCOPED_TRACE(r.name + " seed " + std::to_string(seed));
    const Comparison c = FitAuto(r);
    const ModelAssessment& best = ExpectFamily(c, r, 95.0);
    const double K = r.family == "P1D" ? r.truth[0] : r.truth[0] / r.truth[2];
    const double fitted = best.structure.poles == 1
                              ? ParameterOf(best.fit, "K")
                              : ParameterOf(best.fit, "b0") / ParameterOf(best.fit, "a0");
    EXPECT_NEAR(fitted, K, 0.03 * std::abs(K));
  }
}

TEST(AutoCandidates, AddsTheZeroTheResidualsAskForAndKeepsItOutOtherwise) {
  // A non-minimum-phase plant (a right-half-plane zero at 10 rad/s): the all-pole candidates
  // leave residuals that follow the input, so the zero structure is fitted from the best of
  // them, and wins with the generating parameters (b1, b0 within 2 %, the poles within 2 %).
  const analysis::TransferFunction g({-40.0, 400.0}, {1.0, 30.0, 200.0}, 0.01);
  const std::vector<IoData> data = {testing::Record(g, 0.001, 10.0, 0.01, 5)};
  const Comparison c = FitAndCompare(data, AutoCandidates(data, ComparisonOptions{}));
  const ModelAssessment& best = c.models[c.selected_index];
  ASSERT_EQ(best.structure.Code(), "P2DZ") << c.reason;
  EXPECT_NEAR(ParameterOf(best.fit, "b1"), -40.0, 0.8);
  EXPECT_NEAR(ParameterOf(best.fit, "b0"), 400.0, 8.0);
  EXPECT_NEAR(ParameterOf(best.fit, "a1"), 30.0, 0.6);
  EXPECT_NEAR(ParameterOf(best.fit, "a0"), 200.0, 4.0);
  ExpectBoundedWork(c);
  // The paper's plant has no zero: its P2D's residuals do not follow the input, and no
  // zero structure is fitted.
  const RealisticRecording paper = identune::testing::LongHoldStable(2);
  const Comparison p = FitAuto(paper);
  for (const ModelAssessment& m : p.models) EXPECT_FALSE(m.structure.zero) << CandidateLabel(m);
}

// The real recordings (../shared/datasets/real, see their PROVENANCE.md): the recommended
// family and a floor under its validation fit, 0.5 % below what auto reaches today.
struct RealCase {
  const char* name;
  const char* structure;
  bool dead_zone;
  double min_validation_percent;
};

class RealRecordings : public ::testing::TestWithParam<RealCase> {};

TEST_P(RealRecordings, AutoRecommendsTheFamilyAHandFitFinds) {
  const RealCase& c = GetParam();
  const std::string path = identune::testing::RealRecording(c.name);
  if (path.empty()) IDENTUNE_MISSING_REAL_RECORDING(c.name);
  const std::vector<IoData> data = {ReadCsv(path)};
  const Comparison comparison = FitAndCompare(data, AutoCandidates(data, ComparisonOptions{}));
  const ModelAssessment& best = comparison.models[comparison.selected_index];
  EXPECT_EQ(best.structure.Code(), c.structure) << comparison.reason;
  EXPECT_EQ(best.deadzone != DeadZoneFit::kNone, c.dead_zone) << comparison.reason;
  EXPECT_EQ(best.fit.termination, FitTermination::kConvergence) << best.fit.message;
  EXPECT_GE(best.fit_validation_percent.value_or(0.0), c.min_validation_percent);
  ExpectBoundedWork(comparison);
}

// The motor: the hand fit of the issue (--deadzone symmetric --structures P1D) reaches
// 91.66 %; the dryer's published ARX reaches about 81 % (PROVENANCE.md); the MotoShield's
// first-order check about 80 %.
INSTANTIATE_TEST_SUITE_P(Shared, RealRecordings,
                         ::testing::Values(RealCase{"dcmotor-l298n-staircase", "P1D", true, 91.15},
                                           RealCase{"daisy-dryer", "P2D", false, 85.7},
                                           RealCase{"motoshield-r1-aprbs", "P1D", false, 83.1}),
                         [](const ::testing::TestParamInfo<RealCase>& info) {
                           std::string name = info.param.name;
                           for (char& ch : name) ch = ch == '-' ? '_' : ch;
                           return name;
                         });

}  // namespace
}  // namespace identune::ident
