// The input characteristic v = dz(u - u0) against its definition, point by point.
#include "identune/analysis/input_map.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>

namespace {

using identune::analysis::DeadZone;
using identune::analysis::InputMap;

TEST(InputMap, IdentityWithoutOffsetOrDeadZone) {
  const InputMap map;
  EXPECT_TRUE(map.IsIdentity());
  for (const double u : {-3.5, 0.0, 1e-9, 7.25}) EXPECT_EQ(map(u), u);
}

TEST(InputMap, AsymmetricDeadZoneAfterTheOffset) {
  // dz(u - 0.5) with thresholds -2 and 1: zero for u in [-1.5, 1.5].
  const InputMap map{0.5, DeadZone{-2.0, 1.0, false}};
  EXPECT_FALSE(map.IsIdentity());
  EXPECT_EQ(map(-1.5), 0.0);
  EXPECT_EQ(map(0.0), 0.0);
  EXPECT_EQ(map(1.5), 0.0);
  EXPECT_DOUBLE_EQ(map(4.0), 4.0 - 0.5 - 1.0);
  EXPECT_DOUBLE_EQ(map(-4.0), -4.0 - 0.5 + 2.0);
  EXPECT_DOUBLE_EQ(map(1.75), 0.25);  // continuous at the kink
}

TEST(InputMap, OffsetAloneShifts) {
  const InputMap map{-0.2, std::nullopt};
  EXPECT_DOUBLE_EQ(map(1.0), 1.2);
}

TEST(InputMap, RefusesCrossedOrNonFiniteThresholds) {
  std::string why;
  EXPECT_FALSE((InputMap{0.0, DeadZone{1.0, -1.0, false}}.IsValid(&why)));
  EXPECT_NE(why.find("above the upper"), std::string::npos) << why;
  EXPECT_FALSE((InputMap{std::numeric_limits<double>::quiet_NaN(), std::nullopt}.IsValid(&why)));
  EXPECT_NE(why.find("input offset"), std::string::npos) << why;
  EXPECT_FALSE(
      (InputMap{0.0, DeadZone{-std::numeric_limits<double>::infinity(), 1.0, false}}.IsValid(&why)));
  EXPECT_TRUE((InputMap{0.0, DeadZone{-1.0, -1.0, false}}.IsValid(&why)));
}

}  // namespace
