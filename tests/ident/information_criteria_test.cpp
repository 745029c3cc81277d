#include "identune/ident/information_criteria.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "identune/analysis/error.h"

namespace identune::ident {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(InformationCriteria, MatchesHandComputedValuesForUnitLoss) {
  // N = 10, d = 2, SSR = 10: V = 1, ln V = 0; N (ln 2 pi + 1) = 10 (1.8378770664093453 + 1).
  //   AIC  = 0 + 2*2 + 28.378770664093453                  = 32.378770664093453
  //   AICc = AIC + 2*2*3 / (10 - 2 - 1) = AIC + 12/7         = 34.09305637837917
  //   BIC  = 0 + 2 ln 10 + 28.378770664093453
  //        = 4.605170185988091 + 28.378770664093453          = 32.983940850081545
  //   FPE  = 1 * (1 + 0.2) / (1 - 0.2)                       = 1.5
  const InformationCriteria ic = ComputeInformationCriteria(10.0, 10, 2);
  EXPECT_DOUBLE_EQ(ic.mse, 1.0);
  EXPECT_NEAR(ic.aic, 32.378770664093453, 1e-12);
  EXPECT_NEAR(ic.aicc, 34.09305637837917, 1e-12);
  EXPECT_NEAR(ic.bic, 32.983940850081545, 1e-12);
  EXPECT_NEAR(ic.fpe, 1.5, 1e-15);
}

TEST(InformationCriteria, UsesTheNaturalLogarithmOfTheLoss) {
  // N = 10, d = 2, SSR = 10 e^-2: V = e^-2, N ln V = -20.
  //   AIC = -20 + 4 + 28.378770664093453 = 12.378770664093453
  //   BIC = -20 + 4.605170185988091 + 28.378770664093453 = 12.983940850081545
  //   FPE = e^-2 * 1.5 = 0.20300292485491905
  const InformationCriteria ic = ComputeInformationCriteria(10.0 * std::exp(-2.0), 10, 2);
  EXPECT_NEAR(ic.aic, 12.378770664093453, 1e-12);
  EXPECT_NEAR(ic.bic, 12.983940850081545, 1e-12);
  EXPECT_NEAR(ic.fpe, 0.20300292485491905, 1e-15);
}

TEST(InformationCriteria, AiccCorrectionVanishesAsSamplesGrow) {
  // The correction 2 d (d + 1) / (N - d - 1) for d = 3: 24/96 at N = 100, 24/999996 at 10^6.
  double previous = std::numeric_limits<double>::infinity();
  for (const std::size_t n : {100u, 10'000u, 1'000'000u}) {
    const InformationCriteria ic = ComputeInformationCriteria(0.5 * static_cast<double>(n), n, 3);
    const double correction = ic.aicc - ic.aic;
    EXPECT_NEAR(correction, 24.0 / (static_cast<double>(n) - 4.0), 1e-9 * std::abs(ic.aic)) << n;
    EXPECT_LT(correction, previous);
    previous = correction;
  }
  EXPECT_LT(previous, 3e-5);
}

TEST(InformationCriteria, BicPenaltyExceedsAicPenaltyByDTimesLnNMinus2) {
  const InformationCriteria ic = ComputeInformationCriteria(3.0, 1000, 4);
  EXPECT_NEAR(ic.bic - ic.aic, 4.0 * (std::log(1000.0) - 2.0), 1e-9);
}

TEST(InformationCriteria, PerfectFitStaysFiniteAndRanksFewerParametersFirst) {
  const InformationCriteria two = ComputeInformationCriteria(0.0, 50, 2);
  const InformationCriteria three = ComputeInformationCriteria(0.0, 50, 3);
  for (const double v : {two.aic, two.aicc, two.bic, two.fpe, two.mse}) {
    EXPECT_TRUE(std::isfinite(v)) << v;
  }
  EXPECT_EQ(two.mse, 0.0);
  EXPECT_EQ(two.fpe, 0.0);
  // ln of the floor 1e-300 = -690.7755278982137.
  EXPECT_NEAR(two.aic,
              50.0 * -690.7755278982137 + 4.0 + 50.0 * (std::log(2.0 * std::numbers::pi) + 1.0),
              1e-9 * 50.0 * 690.0);
  EXPECT_LT(two.aic, three.aic);
  EXPECT_LT(two.bic, three.bic);
}

TEST(InformationCriteria, RejectsTooFewSamplesForTheParameters) {
  EXPECT_NO_THROW(ComputeInformationCriteria(1.0, 4, 2));
  EXPECT_THAT(
      [] { ComputeInformationCriteria(1.0, 3, 2); },
      ThrowsMessage<InvalidInput>(HasSubstr("more than parameters + 1 = 3 samples, got 3")));
}

TEST(InformationCriteria, RejectsNegativeOrNonFiniteSumOfSquares) {
  for (const double ssr : {-1e-12, std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::infinity()}) {
    EXPECT_THAT([&] { ComputeInformationCriteria(ssr, 100, 2); },
                ThrowsMessage<InvalidInput>(HasSubstr("finite and >= 0")))
        << ssr;
  }
}

TEST(InformationCriteria, RejectsNegativeParameterCount) {
  EXPECT_THAT([] { ComputeInformationCriteria(1.0, 100, -1); },
              ThrowsMessage<InvalidInput>(HasSubstr("parameters must be >= 0, got -1")));
}

}  // namespace
}  // namespace identune::ident
