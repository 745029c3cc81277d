#include "identune/design/genetic_algorithm.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "identune/analysis/error.h"

namespace identune::design {
namespace {

const std::array<double, 4> kLower = {-5, -5, -5, -5};
const std::array<double, 4> kUpper = {5, 5, 5, 5};
const std::array<double, 4> kOptimum = {0.3, -1.2, 2.5, 0.7};

double Sphere(std::span<const double> x, int) {
  double sum = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) sum += (x[i] - kOptimum[i]) * (x[i] - kOptimum[i]);
  return sum;
}

TEST(MinimizeGenetic, FindsTheMinimumOfASmoothFunction) {
  const GeneticResult r = MinimizeGenetic(kLower, kUpper, Sphere, GeneticOptions{});
  ASSERT_EQ(r.best.size(), 4u);
  // Paper settings: 100 x 200. The box is 10 wide per variable; 2.5e-3 is 0.025 % of it.
  for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(r.best[i], kOptimum[i], 0.05) << i;
  EXPECT_LT(r.best_cost, 2.5e-3);
  EXPECT_EQ(r.termination, GeneticTermination::kMaxGenerations);
  EXPECT_TRUE(r.IsSolutionUsable());
  ASSERT_EQ(r.history.size(), 201u);
  for (std::size_t g = 1; g < r.history.size(); ++g) EXPECT_LE(r.history[g], r.history[g - 1]);
  EXPECT_EQ(r.history.back(), r.best_cost);
  EXPECT_EQ(r.final_costs.front(), r.best_cost);
  // Unchanged offspring are not re-evaluated.
  EXPECT_LT(r.evaluations, 100u * 201u);
  EXPECT_GT(r.evaluations, 100u * 50u);
}

TEST(MinimizeGenetic, IsBitIdenticalForAnyNumberOfThreads) {
  GeneticOptions options;
  options.generations = 60;
  options.threads = 1;
  const GeneticResult one = MinimizeGenetic(kLower, kUpper, Sphere, options);
  options.threads = 2;
  const GeneticResult two = MinimizeGenetic(kLower, kUpper, Sphere, options);
  options.threads = 5;
  const GeneticResult five = MinimizeGenetic(kLower, kUpper, Sphere, options);
  EXPECT_EQ(one.best, two.best);
  EXPECT_EQ(one.history, two.history);
  EXPECT_EQ(one.best, five.best);
  EXPECT_EQ(one.evaluations, five.evaluations);
  options.seed = 2;
  EXPECT_NE(MinimizeGenetic(kLower, kUpper, Sphere, options).best, one.best);
}

TEST(MinimizeGenetic, InfeasiblePointsNeverWin) {
  // The unconstrained optimum is excluded: x0 + x1 must stay below -2 (there the best is
  // on the line x0 + x1 = -2).
  auto constrained = [](std::span<const double> x, int w) {
    return x[0] + x[1] < -2.0 ? Sphere(x, w) : HUGE_VAL;
  };
  const GeneticResult r = MinimizeGenetic(kLower, kUpper, constrained, GeneticOptions{});
  EXPECT_LT(r.best[0] + r.best[1], -2.0);
  // Squared distance of the optimum to the line: ((0.3 - 1.2 + 2)/sqrt(2))^2 = 0.605, a
  // lower bound for every feasible point. A binary GA approaches an active constraint
  // slowly (the tuner polishes its result for that reason); 15 % is what 100 x 200 gives.
  EXPECT_GE(r.best_cost, 0.605);
  EXPECT_LT(r.best_cost, 0.605 * 1.15);
  EXPECT_TRUE(r.IsSolutionUsable());
}

TEST(MinimizeGenetic, ReportsARunWithoutAFeasiblePointAsUnusable) {
  GeneticOptions options;
  options.generations = 5;
  const GeneticResult r = MinimizeGenetic(
      kLower, kUpper, [](std::span<const double>, int) { return HUGE_VAL; }, options);
  EXPECT_EQ(r.termination, GeneticTermination::kNoFeasiblePoint);
  EXPECT_FALSE(r.IsSolutionUsable());
  EXPECT_THAT(r.message, ::testing::HasSubstr("no point of finite cost"));
}

TEST(MinimizeGenetic, KeepsEveryCandidateStrictlyInsideTheBox) {
  const std::array<double, 1> lower = {0.0}, upper = {1.0};
  GeneticOptions options;
  options.bits = 2;  // levels at 1/8, 3/8, 5/8, 7/8
  const GeneticResult r = MinimizeGenetic(
      lower, upper, [](std::span<const double> x, int) { return x[0]; }, options);
  EXPECT_DOUBLE_EQ(r.best[0], 0.125);
}

TEST(MinimizeGenetic, RethrowsTheCostsExceptionAndRejectsBadOptions) {
  GeneticOptions options;
  options.threads = 2;
  EXPECT_THAT(
      [&] {
        MinimizeGenetic(
            kLower, kUpper,
            [](std::span<const double>, int) -> double { throw InvalidInput("bad"); }, options);
      },
      ::testing::ThrowsMessage<InvalidInput>(::testing::StrEq("bad")));
  options.population = 1;
  EXPECT_THAT(
      [&] { MinimizeGenetic(kLower, kUpper, Sphere, options); },
      ::testing::ThrowsMessage<InvalidInput>(::testing::HasSubstr("population 1 is below 2")));
  const std::array<double, 4> inverted = {5, 5, 5, 5};
  EXPECT_THAT([&] { MinimizeGenetic(inverted, kLower, Sphere, GeneticOptions{}); },
              ::testing::ThrowsMessage<InvalidInput>(::testing::HasSubstr("variable 0: bounds")));
}

}  // namespace
}  // namespace identune::design
