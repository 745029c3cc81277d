#include "identune/ident/model_comparison.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
}  // namespace identune::ident
