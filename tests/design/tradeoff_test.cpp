#include "identune/design/tradeoff.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "identune/analysis/error.h"

namespace identune::design {
namespace tradeoff_test {

using analysis::TransferFunction;

const TransferFunction kPaperPlant({1778}, {1, 81.15, 1813}, 0.0188);  // Eq. 19

TEST(TradeoffLimits, SpacesTheLimitsAFactorFourAroundTheCentre) {
  const std::vector<double> mks = TradeoffLimits(TradeoffLimit::kMks, 8.0, 5);
  ASSERT_EQ(mks.size(), 5u);
  const double expected[] = {2.0, 4.0, 8.0, 16.0, 32.0};  // 8 * 4^(-1 .. 1), ratio 2
  for (std::size_t i = 0; i < 5; ++i) EXPECT_NEAR(mks[i], expected[i], 1e-12 * expected[i]);
  // Ms in Ms - 1: 1 + 0.4 * 4^(-1 .. 1).
  const std::vector<double> ms = TradeoffLimits(TradeoffLimit::kMs, 1.4, 3);
  EXPECT_NEAR(ms[0], 1.1, 1e-12);
  EXPECT_NEAR(ms[1], 1.4, 1e-12);
  EXPECT_NEAR(ms[2], 2.6, 1e-12);
  EXPECT_THROW(TradeoffLimits(TradeoffLimit::kMs, 1.0, 10), InvalidInput);
  EXPECT_THROW(TradeoffLimits(TradeoffLimit::kMks, 5.0, 1), InvalidInput);
  EXPECT_THROW(TradeoffLimits(TradeoffLimit::kMks, -1.0, 10), InvalidInput);
}

TEST(MksFloor, IsTheLargestInverseStaticGainAndZeroForIntegratingPlants) {
  const TransferFunction integrating({1.0}, {1.0, 1.0, 0.0}, 0.1);
  const TransferFunction both[] = {kPaperPlant, TransferFunction({2.0}, {1.0, 1.0})};
  EXPECT_DOUBLE_EQ(MksFloor(both), 1813.0 / 1778.0);  // max(1813/1778, 1/2)
  const TransferFunction only[] = {integrating};
  EXPECT_EQ(MksFloor(only), 0.0);
  // No controller with integral action beats it: the tuner's Mks is never below.
  TuningOptions options;
  options.closed_loop.horizon_s = 0.5;
  options.ga.population = 30;
  options.ga.generations = 30;
  const TransferFunction paper[] = {kPaperPlant};
  const TuningResult r = TunePid(paper, options);
  ASSERT_TRUE(r.Mks.has_value());
  EXPECT_GE(*r.Mks, MksFloor(paper));
  const std::vector<double> g = GeometricLimits(1.0, 8.0, 4);
  EXPECT_NEAR(g[1], 2.0, 1e-12);
  EXPECT_NEAR(g[3], 8.0, 1e-12);
  EXPECT_THROW(GeometricLimits(2.0, 1.0, 4), InvalidInput);
}

// The front of the paper's plant under the set-point ISE, Ms from 1.1 to 2.6: relaxing a
// limit cannot raise the optimum, so the objective falls along the front (to the GA's
// accuracy, 1 %); each point meets its own limit by a dense-grid check of |S| that shares
// no code with the tuner's, and matches a tuning at that limit alone.
TEST(SweepTradeoff, TheObjectiveFallsAsTheMsLimitIsRelaxedAndEachPointMeetsItsLimit) {
  TuningOptions options;
  options.closed_loop.horizon_s = 1.0;
  const TransferFunction models[] = {kPaperPlant};
  const std::vector<double> limits = TradeoffLimits(TradeoffLimit::kMs, 1.4, 6);
  int calls = 0;
  const TradeoffFront front =
      SweepTradeoff(models, options, TradeoffLimit::kMs, limits, [&](int done, int total) {
        ++calls;
        EXPECT_EQ(done, calls);
        EXPECT_EQ(total, 6);
      });
  ASSERT_EQ(front.points.size(), limits.size());
  EXPECT_EQ(calls, 6);
  for (std::size_t i = 0; i < front.points.size(); ++i) {
    const TradeoffPoint& p = front.points[i];
    ASSERT_TRUE(p.feasible) << "limit " << p.limit;
    EXPECT_EQ(p.limit, limits[i]);
    EXPECT_LE(p.Ms, p.limit);
    const TransferFunction C = p.gains->Feedback();
    double ms = 0.0;
    for (int k = 0; k < 20000; ++k) {
      const double w = std::pow(10.0, -2.0 + 6.0 * k / 19999.0);
      ms =
          std::max(ms, 1.0 / std::abs(1.0 + C.Evaluate({0.0, w}) * kPaperPlant.Evaluate({0.0, w})));
    }
    EXPECT_LE(ms, p.limit) << "limit " << p.limit;
    if (i > 0) EXPECT_LE(p.objective, 1.01 * front.points[i - 1].objective) << "limit " << p.limit;
  }
  EXPECT_LT(front.points.back().objective, 0.8 * front.points.front().objective);
  TuningOptions alone = options;
  alone.ms_limit = limits[2];
  const TuningResult r = TunePid(models, alone);
  EXPECT_EQ(r.objective, front.points[2].objective);
}

TEST(SweepTradeoff, AnMksFrontSetsTheMksLimitAndKeepsInfeasiblePoints) {
  TuningOptions options;
  options.closed_loop.horizon_s = 0.5;
  options.filter_order = 2;
  options.ga.population = 40;
  options.ga.generations = 40;
  const TransferFunction models[] = {kPaperPlant};
  // Mks >= 1/|G(0)| = 1.0197 for every controller with integral action (C S -> 1/G(0)):
  // a limit of 0.5 is infeasible.
  const std::vector<double> limits = {0.5, 3.0, 6.0};
  const TradeoffFront front = SweepTradeoff(models, options, TradeoffLimit::kMks, limits);
  ASSERT_EQ(front.points.size(), 3u);
  EXPECT_FALSE(front.points[0].feasible);
  EXPECT_FALSE(front.points[0].gains.has_value());
  for (std::size_t i = 1; i < 3; ++i) {
    const TradeoffPoint& p = front.points[i];
    ASSERT_TRUE(p.feasible);
    ASSERT_TRUE(p.Mks.has_value());
    EXPECT_LE(*p.Mks, p.limit);
    EXPECT_EQ(p.gains->filter().order, 2);
  }
  EXPECT_LT(front.points[2].objective, front.points[1].objective);
}

}  // namespace tradeoff_test
}  // namespace identune::design
