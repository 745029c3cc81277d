#include "identune/ident/selection_rule.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace identune::ident {
namespace {

using ::testing::HasSubstr;

// A converged candidate with `parameters` free parameters, a BIC and a validation fit %.
ModelAssessment Candidate(int parameters, double bic, std::optional<double> validation_percent,
                          double mse = 1.0) {
  ModelAssessment m;
  m.fit.model = analysis::ProcessModel::FirstOrder(1.0, 0.1, 0.0);
  m.fit.termination = FitTermination::kConvergence;
  m.fit.free_parameters = parameters;
  m.criteria.bic = bic;
  m.criteria.mse = mse;
  m.fit_validation_percent = validation_percent;
  return m;
}

TEST(SelectModel, ChoosesTheMoreComplexCandidateWhenBothTestsPassByFar) {
  // Validation errors 6 and 5.6 %: MSE ratio (5.6/6)^2 = 0.871, 3000 ln(1/0.871) = 414.
  const Selection s =
      SelectModel({Candidate(6, -1000.0, 94.0), Candidate(7, -1800.0, 94.4)}, {"P2D", "P3D"}, 3000);
  ASSERT_TRUE(s.index);
  EXPECT_EQ(*s.index, 1u);
  EXPECT_THAT(s.reason, HasSubstr("P3D: it clearly beats P2D (BIC lower by 800"));
  EXPECT_THAT(s.reason, HasSubstr("validation MSE lower by 12.9 %"));
}

TEST(SelectModel, KeepsTheSimplerCandidateWhenTheBicGainIsBelowTheBar) {
  const Selection s =
      SelectModel({Candidate(6, -1000.0, 94.0), Candidate(7, -1009.0, 94.4)}, {"P2D", "P3D"}, 3000);
  ASSERT_TRUE(s.index);
  EXPECT_EQ(*s.index, 0u);
  EXPECT_THAT(s.reason, HasSubstr("P2D: no candidate with as many or more parameters clearly "
                                  "beats it (closest, P3D: BIC lower by 9"));
}

TEST(SelectModel, KeepsTheSimplerCandidateWhenValidationDoesNotConfirm) {
  // A large BIC gain on estimation data, but the validation MSE is higher.
  const Selection s =
      SelectModel({Candidate(6, -1000.0, 94.0), Candidate(7, -2000.0, 93.9)}, {"P2D", "P3D"}, 3000);
  EXPECT_EQ(s.index.value_or(99), 0u);
}

TEST(SelectModel, IgnoresAStatisticallyCertainButNegligibleGainOnALongRecord) {
  // 10^6 validation samples: errors 2 and 1.99 % give N_v ln(ratio) = 10^4, but the MSE
  // falls by only 1 %, below the 2 % that must matter.
  const Selection s = SelectModel({Candidate(6, -1e6, 98.0), Candidate(7, -1e6 - 5e4, 98.01)},
                                  {"P2D", "P3D"}, 1000000);
  EXPECT_EQ(s.index.value_or(99), 0u);
}

TEST(SelectModel, DemandsValidationEvidenceThatScalesWithTheSamples) {
  // A 5 % lower MSE (ratio 0.95) on 100 validation samples is 100 ln(1/0.95) = 5.1 < 10.
  const double fit = 100.0 - 10.0 * std::sqrt(0.95);
  EXPECT_EQ(SelectModel({Candidate(6, 0.0, 90.0), Candidate(7, -50.0, fit)}, {"a", "b"}, 100)
                .index.value_or(99),
            0u);
  // The same ratio on 1000 samples is 51: confirmed.
  EXPECT_EQ(SelectModel({Candidate(6, 0.0, 90.0), Candidate(7, -50.0, fit)}, {"a", "b"}, 1000)
                .index.value_or(99),
            1u);
}

TEST(SelectModel, LetsAnEquallyComplexStructureBeatTheFirstListed) {
  // P2D and P1DZ both with 6 parameters: the second fits far better.
  const Selection s = SelectModel({Candidate(6, -1000.0, 90.0), Candidate(6, -1500.0, 95.0)},
                                  {"P2D", "P1DZ"}, 3000);
  EXPECT_EQ(s.index.value_or(99), 1u);
  EXPECT_THAT(s.reason, HasSubstr("P1DZ: it clearly beats P2D"));
}

TEST(SelectModel, OrdersByParametersNotByPosition) {
  // The simpler candidate listed last is still the one kept.
  const Selection s =
      SelectModel({Candidate(7, -1005.0, 94.1), Candidate(6, -1000.0, 94.0)}, {"P3D", "P2D"}, 3000);
  EXPECT_EQ(s.index.value_or(99), 1u);
}

TEST(SelectModel, WithoutValidationUsesTheBicAndTheEstimationMse) {
  const Selection better =
      SelectModel({Candidate(5, 0.0, std::nullopt, 1.0), Candidate(6, -100.0, std::nullopt, 0.9)},
                  {"P1D", "P2D"}, 0);
  EXPECT_EQ(better.index.value_or(99), 1u);
  EXPECT_THAT(better.reason, HasSubstr("estimation MSE lower by 10.0 %"));
  const Selection noise =
      SelectModel({Candidate(5, 0.0, std::nullopt, 1.0), Candidate(6, 5.0, std::nullopt, 0.999)},
                  {"P1D", "P2D"}, 0);
  EXPECT_EQ(noise.index.value_or(99), 0u);
}

TEST(SelectModel, SkipsCandidatesThatDidNotConverge) {
  ModelAssessment failed = Candidate(7, -5000.0, 99.0);
  failed.fit.termination = FitTermination::kNoConvergence;
  const Selection s = SelectModel({Candidate(6, -1000.0, 94.0), failed}, {"P2D", "P3D"}, 3000);
  EXPECT_EQ(s.index.value_or(99), 0u);
  ModelAssessment none;
  EXPECT_FALSE(SelectModel({none}, {"P1D"}, 3000).index);
}

TEST(SelectModel, StatesTheThresholdsItApplies) {
  // kSelectionRule is what --help and models.json show: it must name the constants used.
  const std::string rule = kSelectionRule;
  EXPECT_THAT(rule, HasSubstr(fmt::format("BIC on the estimation data is lower by more than {:g}",
                                          kBicEvidence)));
  EXPECT_THAT(rule, HasSubstr(fmt::format("lower by more than {:g} % with N_v ln(MSE ratio) > {:g}",
                                          100.0 * kMinMseReduction, kValidationEvidence)));
}

}  // namespace
}  // namespace identune::ident
