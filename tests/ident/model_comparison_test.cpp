#include "identune/ident/model_comparison.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "identune/analysis/discretization.h"
#include "identune/analysis/error.h"
#include "identune/analysis/simulation.h"
#include "identune/ident/excitation.h"
#include "identune/ident/fit_metrics.h"
#include "synthetic_recording.h"

namespace identune::ident {
namespace {

using analysis::TransferFunction;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

using testing::Record;

TEST(FitAndCompare, SelectsSecondOrderForThePaperPlantAndMatchesTheTrueModelsValidationFit) {
  const TransferFunction truth({1778}, {1, 81.15, 1813}, 0.0188);
  const IoData data = Record(truth, 0.001, 10.0, 0.02, 1);
  const Comparison c = FitAndCompare({data}, {});
  ASSERT_EQ(c.models.size(), 3u);
  EXPECT_EQ(c.models[c.selected_index].fit.model->order(), 2) << c.reason;
  EXPECT_EQ(c.estimation_samples, 7001u);
  EXPECT_EQ(c.validation_samples, 3000u);
  // The true model's validation fit on the same tail (it starts at rest, as the data).
  const std::vector<double> y_true =
      analysis::Simulate(analysis::SampledPlant(truth, 0.001), data.u());
  const std::span<const double> tail_y(data.y().data() + 7001, 3000),
      tail_true(y_true.data() + 7001, 3000);
  const double true_fit = FitPercent(tail_y, tail_true);
  EXPECT_NEAR(*c.models[c.selected_index].fit_validation_percent, true_fit, 0.5);
}

TEST(FitAndCompare, SelectsFirstOrderForAFirstOrderPlant) {
  const TransferFunction truth({3.0}, {0.05, 1.0}, 0.012);
  const Comparison c = FitAndCompare({Record(truth, 0.001, 10.0, 0.02, 2)}, {});
  EXPECT_EQ(c.models[c.selected_index].fit.model->order(), 1) << c.reason;
}

TEST(FitAndCompare, SelectsThirdOrderForAThirdOrderPlant) {
  // (s + 20)^3 with a gain of 2 and 10 ms deadtime.
  const TransferFunction truth({16000}, {1, 60, 1200, 8000}, 0.01);
  const Comparison c = FitAndCompare({Record(truth, 0.001, 10.0, 0.005, 3)}, {});
  EXPECT_EQ(c.models[c.selected_index].fit.model->order(), 3) << c.reason;
}

TEST(FitAndCompare, ScoresExplicitValidationExperiments) {
  const TransferFunction truth({1778}, {1, 81.15, 1813}, 0.0188);
  ComparisonOptions options;
  options.structures = {{2, false, false}};
  const Comparison c = FitAndCompare({Record(truth, 0.001, 5.0, 0.0, 4)}, options,
                                     {Record(truth, 0.001, 3.0, 0.0, 5)});
  EXPECT_EQ(c.validation_samples, 3001u);
  EXPECT_GT(*c.models[0].fit_validation_percent, 99.99);
}

TEST(ComparisonOptions, RejectsDecreasingOrders) {
  ComparisonOptions options;
  options.structures = {{2, false, false}, {1, false, false}};
  EXPECT_THAT([&] { FitAndCompare({}, options); },
              ThrowsMessage<InvalidInput>(HasSubstr("orders must be increasing")));
}

// The plant of issue 15: lags 100, 50 and 20 ms, deadtime 13 ms, unit gain, so the 0..5
// multi-level steps give an output range of about 5 and 1 % noise is 0.05.
TransferFunction IssueThirdOrderPlant() {
  const double a = 0.1, b = 0.05, c = 0.02;
  return TransferFunction({1.0}, {a * b * c, a * b + a * c + b * c, a + b + c, 1.0}, 0.013);
}

// A PRBS record of `g` (0..5, bits of hold_s, 10^4 samples at 1 ms, from rest) with seeded
// white noise of 1 % of the noise-free output's range.
IoData PrbsRecord(const TransferFunction& g, double hold_s, std::uint64_t seed) {
  ExcitationOptions excitation;
  excitation.Ts = 0.001;
  excitation.duration_s = 9.999;
  excitation.hold_s = hold_s;
  excitation.seed = seed;
  const std::vector<double> u = Prbs(excitation);
  std::vector<double> y = analysis::Simulate(analysis::SampledPlant(g, 0.001), u);
  const auto [lo, hi] = std::minmax_element(y.begin(), y.end());
  AddGaussianNoise(y, 0.01 * (*hi - *lo), seed);
  return IoData::FromSamples(u, y, 0.001);
}

TEST(FitAndCompare, SelectsThirdOrderWhenTheEvidenceForTheFastLagIsOverwhelming) {
  const IoData data = PrbsRecord(IssueThirdOrderPlant(), 0.05, 15);
  ASSERT_EQ(data.size(), 10000u);
  const Comparison c = FitAndCompare({data}, {});
  ASSERT_EQ(c.models.size(), 3u);
  const ModelAssessment &second = c.models[1], &third = c.models[2];
  // The issue's situation: the BIC prefers order 3 by hundreds, but order 3 does not
  // remove 10 % of order 2's validation fit-% error, which the former rule demanded.
  EXPECT_GT(second.criteria.bic - third.criteria.bic, 500.0);
  EXPECT_GT(100.0 - *third.fit_validation_percent, 0.9 * (100.0 - *second.fit_validation_percent));
  const ModelAssessment& best = c.models[c.selected_index];
  EXPECT_EQ(best.structure.order(), 3) << c.reason;
  // The true deadtime within 2 ms (a tenth of the fastest lag); order 2 absorbs the fast
  // lag into a deadtime of about 26 ms.
  EXPECT_NEAR(best.fit.model->theta(), 0.013, 0.002) << c.reason;
  EXPECT_GT(second.fit.model->theta(), 0.020);
  EXPECT_THAT(c.reason, HasSubstr("P3D: it clearly beats P2D (BIC lower by"));
}

TEST(FitAndCompare, KeepsFirstOrderWhenTheExtraPolesFitNoise) {
  // The same excitation and noise as the third-order test, a first-order plant.
  const TransferFunction truth({1.0}, {0.1, 1.0}, 0.013);
  const Comparison c = FitAndCompare({PrbsRecord(truth, 0.05, 16)}, {});
  EXPECT_EQ(c.models[c.selected_index].structure.order(), 1) << c.reason;
  EXPECT_THAT(c.reason, HasSubstr("P1D: no candidate with as many or more parameters"));
}

TEST(FitAndCompare, SelectsSecondOrderForASecondOrderPlantUnderThePrbs) {
  // Lags 100 and 50 ms: (0.1 s + 1)(0.05 s + 1).
  const TransferFunction truth({1.0}, {0.005, 0.15, 1.0}, 0.013);
  const Comparison c = FitAndCompare({PrbsRecord(truth, 0.05, 17)}, {});
  const ModelAssessment& best = c.models[c.selected_index];
  EXPECT_EQ(best.structure.order(), 2) << c.reason;
  EXPECT_NEAR(best.fit.model->theta(), 0.013, 0.002) << c.reason;
}

TEST(FitAndCompare, IntegratingFirstOrderFitsItsOwnDataBestAmongTheIntegrators) {
  // Voltage to position, K 0.8 (m/s)/V, tau 50 ms, theta 12 ms, input offset 2.3 V; data
  // from analysis::Simulate on the mapped input (testing::RecordMapped).
  const TransferFunction truth({0.8 / 0.05}, {1.0, 1.0 / 0.05, 0.0}, 0.012);
  const IoData data = testing::RecordMapped(truth, {2.3, std::nullopt}, 0.001, 10.0, 0.002, 31, 0.4);
  ComparisonOptions options;
  options.structures = {{0, false, true}, {1, false, true}, {2, false, true}};
  const Comparison c = FitAndCompare({data}, options);
  ASSERT_EQ(c.models.size(), 3u);
  for (const ModelAssessment& m : c.models) {
    ASSERT_TRUE(m.fit.IsSolutionUsable()) << m.structure.Code() << ": " << m.fit.BriefReport();
    ASSERT_TRUE(m.fit_validation_percent.has_value());
    EXPECT_EQ(m.fit.model->structure(), m.structure);
  }
  const double p0 = *c.models[0].fit_validation_percent, p1 = *c.models[1].fit_validation_percent,
               p2 = *c.models[2].fit_validation_percent;
  // The lag-free integrator misses the 50 ms lag; P2DI has one pole to spare and can only
  // tie (within the noise: 0.05 percentage points).
  EXPECT_GT(p1, p0);
  EXPECT_GT(p1, p2 - 0.05);
  EXPECT_GT(p1, 99.0);
}

TEST(FitAndCompare, WarnsOfADeadtimeAtTheEndOfTheSearchedRange) {
  // A 1.5 s deadtime in a 10 s record: the default range is 20 % of the 701-sample
  // estimation part, [0, 1.402] s, so the fit ends at its edge and says so; a range wide
  // enough finds it.
  const TransferFunction truth({2.0}, {0.5, 1.0}, 1.5);
  const IoData data = Record(truth, 0.01, 10.0, 0.01, 3, false, 0.0, 1.0);
  ComparisonOptions options;
  options.structures = {{1, false, false}};
  const Comparison narrow = FitAndCompare({data}, options);
  ASSERT_TRUE(narrow.models[0].fit.model.has_value());
  EXPECT_NEAR(narrow.models[0].fit.max_delay_s, 0.2 * 701 * 0.01, 1e-12);
  EXPECT_GT(narrow.models[0].fit.model->theta(), 1.402 - 0.0281);  // within 2 % of the range
  EXPECT_THAT(narrow.warnings, ::testing::Contains(::testing::AllOf(
                                   HasSubstr("lies at the end of the searched range [0, 1.402] s"),
                                   HasSubstr("widen the range (ProcessFitOptions::max_delay_s)"))));
  options.fit.max_delay_s = 3.0;
  const Comparison wide = FitAndCompare({data}, options);
  ASSERT_TRUE(wide.models[0].fit.model.has_value());
  EXPECT_NEAR(wide.models[0].fit.model->theta(), 1.5, 0.005);
  for (const std::string& w : wide.warnings) EXPECT_THAT(w, ::testing::Not(HasSubstr("end of")));
}

TEST(ComparisonOptions, RefusesAStructureListedAfterTheOneItSeeds) {
  ComparisonOptions options;
  options.structures = {{1, false, true}, {0, false, true}};
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("lists P0DI after P1DI"));
  options.structures = {{1, true, true}};
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("ComparisonOptions::structures: P1DZI is not"));
}

}  // namespace
}  // namespace identune::ident
