#include "identune/analysis/loop_limits.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstddef>
#include <vector>

#include "identune/analysis/transfer_function.h"

namespace identune::analysis {
namespace {

TEST(LoopLimits, NeutralLoopNeedsADeadtimeAndAUnitLimit) {
  EXPECT_TRUE(IsNeutralLoop(1.0, 0.1));
  EXPECT_TRUE(IsNeutralLoop(-1.5, 0.1));
  EXPECT_FALSE(IsNeutralLoop(0.999, 0.1));
  EXPECT_FALSE(IsNeutralLoop(2.0, 0.0));
}

TEST(LoopLimits, MsAtInfinityIsTheCirclesClosestApproachWithADeadtime) {
  EXPECT_DOUBLE_EQ(MsAtInfinity(0.5, 0.1), 2.0);  // 1/(1 - |0.5|)
  EXPECT_DOUBLE_EQ(MsAtInfinity(-0.5, 0.1), 2.0);
  EXPECT_DOUBLE_EQ(MsAtInfinity(-0.5, 0.0), 2.0);  // 1/|1 - 0.5|
  EXPECT_DOUBLE_EQ(MsAtInfinity(0.5, 0.0), 2.0 / 3.0);
  EXPECT_EQ(MsAtInfinity(0.0, 0.0), 1.0);  // strictly proper
  EXPECT_DOUBLE_EQ(MtAtInfinity(0.5, 0.1), 1.0);
  EXPECT_EQ(MtAtInfinity(0.0, 0.1), 0.0);
  const TransferFunction g({3.0, 1.0}, {2.0, 5.0});
  EXPECT_EQ(RationalPartAtInfinity(g), 1.5);
  EXPECT_EQ(RationalPartAtInfinity(TransferFunction({1.0}, {1.0, 1.0})), 0.0);
  const std::complex<double> at_two = RationalPartAt(g, 2.0);  // (1 + 6j)/(5 + 4j)
  EXPECT_NEAR(at_two.real(), 29.0 / 41.0, 1e-15);
  EXPECT_NEAR(at_two.imag(), 26.0 / 41.0, 1e-15);
}

TEST(LoopLimits, GridSpansThreeDecadesBeyondTheLowestAndHighestFeature) {
  const std::vector<std::complex<double>> zeros = {{-4.0, 3.0}};  // |z| = 5
  const std::vector<std::complex<double>> poles = {{-2.0, 0.0}, {-40.0, 0.0}};
  const GridSpan span = FeatureGridSpan(zeros, poles, 0.01);  // 1/theta = 100
  EXPECT_DOUBLE_EQ(span.lo, 2e-3);
  EXPECT_DOUBLE_EQ(span.hi, 1e5);
  EXPECT_DOUBLE_EQ(FeatureGridSpan(zeros, poles, 0.0, {0.1}).lo, 1e-4);  // an extra feature
  const GridSpan none = FeatureGridSpan({}, {}, 0.0);  // a static gain: around 1 rad/s
  EXPECT_DOUBLE_EQ(none.lo, 1e-3);
  EXPECT_DOUBLE_EQ(none.hi, 1e3);
}

TEST(LoopLimits, GridLaysTheRuleCountOfLogSpacedPointsOverItsSpan) {
  EXPECT_EQ(LoopGridCount(1.0, 1e3, 60.0), 181);  // three decades at 60, both ends
  EXPECT_EQ(LoopGridCount(1.0, 2.0, 60.0), 20);   // ceil(0.30103 * 60) + 1
  const std::vector<double> w = LoopGrid({1e-2, 1e2}, 10.0);
  ASSERT_EQ(w.size(), 41u);
  EXPECT_EQ(w.front(), 1e-2);
  EXPECT_NEAR(w.back(), 1e2, 1e-12);
  for (std::size_t i = 1; i < w.size(); ++i) {
    EXPECT_NEAR(w[i] / w[i - 1], std::pow(10.0, 0.1), 1e-12) << i;
  }
}

TEST(LoopLimits, GridTopRisesUntilSettledOrOutOfSteps) {
  const auto below_150 = [](double w) { return w < 150.0; };
  EXPECT_EQ(RaiseGridTop(1.0, 10.0, 40, below_150), 1000.0);
  EXPECT_EQ(RaiseGridTop(1.0, 10.0, 2, below_150), 100.0);     // out of steps
  EXPECT_EQ(RaiseGridTop(200.0, 10.0, 40, below_150), 200.0);  // settled already
}

}  // namespace
}  // namespace identune::analysis
