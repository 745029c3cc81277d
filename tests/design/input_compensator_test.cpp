#include "identune/design/input_compensator.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>

#include "identune/analysis/error.h"

namespace identune::design {
namespace {

// The model of the brief: offset 0.3, dead zone [-2, 1.8]; w = 0.1 * 3.8 = 0.38.
const analysis::InputMap kDriveInput{0.3, analysis::DeadZone{-2.0, 1.8}};

TEST(Compensate, IsTheExactInverseOfTheDeadZoneOutsideTheBand) {
  const InputCompensator k = CompensatorFor(kDriveInput);
  EXPECT_DOUBLE_EQ(k.w, 0.38);
  EXPECT_EQ(k.u0, 0.3);
  EXPECT_EQ(k.lower, -2.0);
  EXPECT_EQ(k.upper, 1.8);
  // dz(u0 + c + upper - u0) = c: exact but for the rounding of two additions and one
  // subtraction, at most a few ulps of the largest magnitude involved (|c| + 2.1).
  const double eps = std::numeric_limits<double>::epsilon();
  for (const double c : {0.3801, 0.5, 1.0, 7.25, 1234.5, -0.3801, -0.5, -1.0, -7.25, -1234.5}) {
    const double u = Compensate(k, c);
    EXPECT_NEAR(kDriveInput(u), c, 4.0 * eps * (std::abs(c) + 2.1)) << c;
    EXPECT_TRUE(u - 0.3 > 1.8 || u - 0.3 < -2.0) << c;  // the applied u left the dead zone
  }
}

TEST(Compensate, IsContinuousAtTheBandEdges) {
  const InputCompensator k = CompensatorFor(kDriveInput);
  // At c = +-w the band's line meets the branches u0 + c + upper and u0 + c + lower
  // (c = w is still in the band: the band formula evaluated there).
  EXPECT_NEAR(Compensate(k, k.w), 0.3 + 0.38 + 1.8, 1e-14);
  EXPECT_NEAR(Compensate(k, -k.w), 0.3 - 0.38 - 2.0, 1e-14);
  const double above = std::nextafter(k.w, HUGE_VAL), below = std::nextafter(-k.w, -HUGE_VAL);
  EXPECT_NEAR(Compensate(k, above), Compensate(k, k.w), 1e-14);
  EXPECT_NEAR(Compensate(k, below), Compensate(k, -k.w), 1e-14);
}

TEST(Compensate, FollowsTheBandsLineInside) {
  const InputCompensator k = CompensatorFor(kDriveInput);
  // u = u0 + c (1 + (upper - lower)/(2 w)) + (upper + lower)/2, slope 1 + 3.8/0.76 = 6:
  // c = 0 gives 0.3 - 0.1 = 0.2, c = 0.19 gives 0.2 + 6 * 0.19 = 1.34, c = -0.19 -0.94.
  EXPECT_NEAR(Compensate(k, 0.0), 0.2, 1e-15);
  EXPECT_NEAR(Compensate(k, 0.19), 1.34, 1e-14);
  EXPECT_NEAR(Compensate(k, -0.19), -0.94, 1e-14);
  // Inside the band but not in its residual dead zone (|c| > w 3.8/(3.8 + 0.76) = w/1.2):
  // the plant sees dz(u - u0) = (6 c - 0.1) - 1.8 for c > 0, 0.2 at c = 0.35.
  EXPECT_NEAR(kDriveInput(Compensate(k, 0.35)), 6.0 * 0.35 - 0.1 - 1.8, 1e-14);
  EXPECT_EQ(kDriveInput(Compensate(k, 0.3)), 0.0);  // 6 * 0.3 - 0.1 = 1.7 < upper
}

TEST(Compensate, OffsetOnlyIsAShiftEverywhere) {
  const InputCompensator k = CompensatorFor(analysis::InputMap{0.5, std::nullopt});
  EXPECT_EQ(k.w, 0.0);
  for (const double c : {-1.0, -0.0, 0.0, 0.25, 3.0}) EXPECT_EQ(Compensate(k, c), 0.5 + c) << c;
}

TEST(CompensatorFor, RefusesABandThatIsNotPositiveAndAnInvalidMap) {
  EXPECT_THAT([] { CompensatorFor(kDriveInput, 0.0); },
              ::testing::ThrowsMessage<InvalidInput>(::testing::HasSubstr("band fraction 0")));
  EXPECT_THAT(
      [] { CompensatorFor(analysis::InputMap{0.0, analysis::DeadZone{1.0, -1.0}}); },
      ::testing::ThrowsMessage<InvalidInput>(::testing::HasSubstr("lower threshold 1 is above")));
  std::string why;
  EXPECT_FALSE((InputCompensator{0.0, -1.0, 1.0, 0.0}.IsValid(&why)));
  EXPECT_THAT(why, ::testing::HasSubstr("w is 0"));
}

TEST(RequireLimitsBeyondDeadZone, RefusesLimitsInsideTheZoneAndAllowsADriveThatCannotReverse) {
  const InputCompensator k = CompensatorFor(kDriveInput);  // zone [-1.7, 2.1] in u
  EXPECT_THAT([&] { RequireLimitsBeyondDeadZone(k, -1.5, 2.0); },
              ::testing::ThrowsMessage<InvalidInput>(::testing::HasSubstr(
                  "dead zone [-1.7, 2.1] (about u0 0.3) is wider than the actuator range [-1.5, 2]")));
  EXPECT_NO_THROW(RequireLimitsBeyondDeadZone(k, 0.0, 5.0));    // the upper side reachable
  EXPECT_NO_THROW(RequireLimitsBeyondDeadZone(k, -5.0, 1.0));   // the lower side reachable
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_NO_THROW(RequireLimitsBeyondDeadZone(k, -inf, inf));  // no limits
  EXPECT_NO_THROW(RequireLimitsBeyondDeadZone(CompensatorFor({0.3, std::nullopt}), 0.0, 0.1));
}

}  // namespace
}  // namespace identune::design
