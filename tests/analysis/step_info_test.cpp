#include "identune/analysis/step_info.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "identune/analysis/error.h"
#include "identune/analysis/simulation.h"

namespace identune::analysis {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(StepInfo, FirstOrderRiseAndSettlingTimesMatchClosedForm) {
  // Rise 10-90 %: tau ln 9. Settling into 2 %: theta + tau ln 50. No overshoot.
  const double tau = 0.1, theta = 0.05, Ts = 1e-4;
  const auto y = StepResponse(TransferFunction({1.0}, {tau, 1.0}, theta), Ts, 20000);
  const StepInfo info = ComputeStepInfo(y, Ts, 1.0);
  ASSERT_TRUE(info.rise_time_s && info.settling_time_s);
  EXPECT_NEAR(*info.rise_time_s, tau * std::log(9.0), 1e-6);
  EXPECT_NEAR(*info.settling_time_s, theta + tau * std::log(50.0), 1e-6);
  EXPECT_EQ(info.overshoot_percent, 0.0);
}

TEST(StepInfo, UnderdampedOvershootMatchesDampingFormula) {
  // wn = 10, zeta = 0.2: overshoot 100 exp(-zeta pi/sqrt(1 - zeta^2)) = 52.66 %,
  // peak time pi/wd.
  const double zeta = 0.2, wn = 10.0, Ts = 1e-4;
  const auto y = StepResponse(TransferFunction({100.0}, {1.0, 4.0, 100.0}), Ts, 40000);
  const StepInfo info = ComputeStepInfo(y, Ts, 1.0);
  const double root = std::sqrt(1.0 - zeta * zeta);
  EXPECT_NEAR(info.overshoot_percent, 100.0 * std::exp(-zeta * std::numbers::pi / root), 1e-4);
  EXPECT_NEAR(info.peak_time_s, std::numbers::pi / (wn * root), Ts);
}

TEST(StepInfo, ReportsNoSettlingWhenRecordEndsOutsideTheBand) {
  const auto y = StepResponse(TransferFunction({1.0}, {1.0, 1.0}), 0.01, 100);  // 1 s of tau 1 s
  const StepInfo info = ComputeStepInfo(y, 0.01, 1.0);
  EXPECT_FALSE(info.settling_time_s.has_value());
  EXPECT_FALSE(info.rise_time_s.has_value());  // reaches only 63 %
}

TEST(StepInfo, RejectsZeroFinalValue) {
  const std::vector<double> y = {0.0, 1.0};
  EXPECT_THAT([&] { ComputeStepInfo(y, 0.1, 0.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("final value 0")));
}

}  // namespace
}  // namespace identune::analysis
