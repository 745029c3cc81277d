#include "identune/design/mechanism_drive.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vector>

#include "identune/analysis/error.h"

namespace identune::design {
namespace {

// A motor ramp w(t) = 200 t rad/s through a gear of 10: the trapezoidal sum is exact for a
// linear speed, so the input angle is q = 10 t^2 and the screw turns at
// dphi/dq(q mod 2 pi) * 20 t. Reference dphi/dq: an independent script (python3) that
// places the slider by the header's construction, the coupler point as the intersection of
// the circles about a (r3) and b0 (r4), c_x = b_x + sqrt(r5^2 - (r6 - b_y)^2),
// phi = 2 pi c_x / pitch, differentiated by central differences with two Richardson steps
// (agreeing to 1e-11). Tolerance 1e-8 relative.
TEST(ScrewSpeedHistory, MotorRampMatchesAnIndependentKinematicCalculation) {
  const double Ts = 0.001;
  std::vector<double> motor(1001);
  for (std::size_t k = 0; k < motor.size(); ++k) motor[k] = 200.0 * static_cast<double>(k) * Ts;
  const std::vector<double> screw =
      ScrewSpeedHistory(MechanismDimensions::PaperTable1(), motor, 10.0, Ts);
  ASSERT_EQ(screw.size(), motor.size());
  EXPECT_EQ(screw[0], 0.0);
  EXPECT_NEAR(screw[250], -120.32720751875, 120.3 * 1e-8);  // q = 0.625 rad
  EXPECT_NEAR(screw[500], 95.624706849958, 95.6 * 1e-8);    // q = 2.5 rad
  EXPECT_NEAR(screw[900], -26.683968810016, 26.7 * 1e-8);   // q = 8.1 rad, one turn on
}

TEST(ScrewSpeedHistory, RefusesAnAngleWhereTheLinkageDoesNotAssembleAndBadArguments) {
  MechanismDimensions long_coupler = MechanismDimensions::PaperTable1();
  long_coupler.r3 = 125.0;
  const std::vector<double> motor(2000, 100.0);  // 10 rad/s at the input: 20 rad in 2 s
  EXPECT_THAT([&] { ScrewSpeedHistory(long_coupler, motor, 10.0, 0.001); },
              ::testing::ThrowsMessage<InvalidInput>(
                  ::testing::HasSubstr("the linkage cannot be assembled at the input angle")));
  const MechanismDimensions table1 = MechanismDimensions::PaperTable1();
  EXPECT_THAT(
      [&] { ScrewSpeedHistory(table1, motor, 0.0, 0.001); },
      ::testing::ThrowsMessage<InvalidInput>(::testing::HasSubstr("gear ratio 0 is not positive")));
  EXPECT_THAT([&] { ScrewSpeedHistory(table1, motor, 10.0, -1.0); },
              ::testing::ThrowsMessage<InvalidInput>(::testing::HasSubstr("Ts -1 s")));
}

}  // namespace
}  // namespace identune::design
