#include "identune/design/tuning_rules.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "identune/analysis/error.h"

namespace identune::design {
namespace {

using analysis::TransferFunction;

TEST(ZieglerNichols, UltimateSensitivityRule) {
  const RuleResult r = ZieglerNichols(3.09, 0.1, 10.0);
  ASSERT_TRUE(r.gains);
  EXPECT_DOUBLE_EQ(r.gains->Kp(), 0.6 * 3.09);
  EXPECT_DOUBLE_EQ(r.gains->Ti(), 0.05);
  EXPECT_DOUBLE_EQ(r.gains->Td(), 0.0125);
  EXPECT_DOUBLE_EQ(r.gains->b(), 1.0);
  EXPECT_FALSE(ZieglerNichols(std::nullopt, std::nullopt, 10.0).gains);
}

TEST(Amigo, HandComputedFromItsFormulas) {
  // K 1, T 1, L 0.5: Kp = 0.2 + 0.45 * 2 = 1.1, Ti = (0.2 + 0.8)/(0.5 + 0.1) * 0.5 = 5/6,
  // Td = 0.5 * 0.5/(0.15 + 1) = 0.25/1.15, tau = 1/3 <= 0.5 so b = 0.
  const RuleResult r = Amigo({1.0, 1.0, 0.5, ""}, 10.0);
  ASSERT_TRUE(r.gains);
  EXPECT_DOUBLE_EQ(r.gains->Kp(), 1.1);
  EXPECT_DOUBLE_EQ(r.gains->Ti(), 5.0 / 6.0);
  EXPECT_DOUBLE_EQ(r.gains->Td(), 0.25 / 1.15);
  EXPECT_DOUBLE_EQ(r.gains->b(), 0.0);
  EXPECT_DOUBLE_EQ(Amigo({1.0, 1.0, 2.0, ""}, 10.0).gains->b(), 1.0);  // tau = 2/3
  EXPECT_FALSE(Amigo({1.0, 1.0, 0.0, ""}, 10.0).gains);
}

TEST(Simc, TightPiSetting) {
  // K 2, T 1, L 0.2, tau_c = 0.2: Kp = 1/(2 * 0.4) = 1.25, Ti = min(1, 1.6) = 1.
  const RuleResult r = Simc({2.0, 1.0, 0.2, ""}, 10.0);
  ASSERT_TRUE(r.gains);
  EXPECT_DOUBLE_EQ(r.gains->Kp(), 1.25);
  EXPECT_DOUBLE_EQ(r.gains->Ti(), 1.0);
  EXPECT_DOUBLE_EQ(r.gains->Td(), 0.0);
  // A slow plant: Ti is capped at 4 (tau_c + L).
  EXPECT_DOUBLE_EQ(Simc({2.0, 10.0, 0.2, ""}, 10.0).gains->Ti(), 1.6);
}

TEST(ApproximateFopdt, FirstOrderModelIsTakenAsIs) {
  const Fopdt m = ApproximateFopdt(TransferFunction({2.0}, {0.5, 1.0}, 0.1));
  EXPECT_DOUBLE_EQ(m.K, 2.0);
  EXPECT_DOUBLE_EQ(m.tau, 0.5);
  EXPECT_DOUBLE_EQ(m.theta, 0.1);
}

TEST(ApproximateFopdt, TwoPointMethodRecoversANearlyFirstOrderPlant) {
  // 3 e^(-0.5 s)/((s + 1)(0.01 s + 1)): the fast pole adds about 0.01 s of apparent
  // deadtime. For an exact first-order response the method gives T = 1.5 * 0.667 T =
  // 1.0005 T, so T within 1 % and L within 0.02 s.
  const TransferFunction g({300.0}, {1.0, 101.0, 100.0}, 0.5);
  const Fopdt m = ApproximateFopdt(g);
  EXPECT_NEAR(m.K, 3.0, 1e-12);
  EXPECT_NEAR(m.tau, 1.0, 0.01);
  EXPECT_NEAR(m.theta, 0.51, 0.02);
}

TEST(ApproximateFopdt, RefusesIntegratingAndUnstablePlants) {
  EXPECT_THAT(
      [] {
        ApproximateFopdt(TransferFunction({1.0}, {1.0, 1.0, 0.0}));
      },
      ::testing::ThrowsMessage<InvalidInput>(::testing::HasSubstr("static gain")));
  EXPECT_THAT(
      [] {
        ApproximateFopdt(TransferFunction({1.0}, {1.0, -1.0, 2.0}));
      },
      ::testing::ThrowsMessage<InvalidInput>(::testing::HasSubstr("not stable")));
}

}  // namespace
}  // namespace identune::design
