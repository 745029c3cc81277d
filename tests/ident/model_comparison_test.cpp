#include "identune/ident/model_comparison.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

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
