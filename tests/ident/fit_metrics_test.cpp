#include "identune/ident/fit_metrics.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "identune/analysis/error.h"

namespace identune::ident {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(FitPercent, IsHundredForPerfectModelAndZeroForTheMean) {
  const std::vector<double> y = {1.0, 3.0, 2.0, 6.0};
  EXPECT_DOUBLE_EQ(FitPercent(y, y), 100.0);
  const std::vector<double> mean(4, 3.0);
  EXPECT_DOUBLE_EQ(FitPercent(y, mean), 0.0);
}

TEST(FitPercent, MatchesHandComputedValue) {
  // y - mean = {-1, 1}, error = {0.5, 0.5}: fit = 100 (1 - sqrt(0.5/2)) = 50.
  const std::vector<double> y = {1.0, 3.0}, model = {1.5, 2.5};
  EXPECT_DOUBLE_EQ(FitPercent(y, model), 50.0);
}

TEST(FitPercent, RejectsConstantMeasurement) {
  const std::vector<double> y(3, 2.0);
  EXPECT_THAT([&] { FitPercent(y, y); },
              ThrowsMessage<InvalidInput>(HasSubstr("measured output is constant")));
}

TEST(FitPercent, RejectsDifferentLengths) {
  const std::vector<double> a(3, 1.0), b(2, 1.0);
  EXPECT_THAT([&] { FitPercent(a, b); }, ThrowsMessage<InvalidInput>(HasSubstr("3 and 2")));
}

}  // namespace
}  // namespace identune::ident
