#include "identune/analysis/random.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

namespace identune::analysis {
namespace {

TEST(Random, MatchesSplitMix64sPublishedReferenceOutputs) {
  // The reference vectors of SplitMix64 (Steele, Lea and Flood; Vigna's splitmix64.c) as
  // other implementations pin them: seed 0 and seed 1234567, the first three outputs.
  Random zero(0);
  EXPECT_EQ(zero.Next(), 16294208416658607535ULL);
  EXPECT_EQ(zero.Next(), 7960286522194355700ULL);
  EXPECT_EQ(zero.Next(), 487617019471545679ULL);
  Random other(1234567);
  EXPECT_EQ(other.Next(), 6457827717110365317ULL);
  EXPECT_EQ(other.Next(), 3203168211198807973ULL);
  EXPECT_EQ(other.Next(), 9817491932198370423ULL);
}

TEST(Random, UniformTakesTheTop53BitsOfTheNextOutput) {
  Random random(0);
  EXPECT_EQ(random.Uniform(), static_cast<double>(16294208416658607535ULL >> 11) * 0x1.0p-53);
}

TEST(Random, NormalHasUnitVarianceAndZeroMean) {
  // 10^5 draws: the sample mean's standard deviation is 0.0032, the variance's 0.0045;
  // the bounds are 5 of them.
  Random random(3);
  double sum = 0.0, sum_sq = 0.0;
  constexpr int kDraws = 100000;
  for (int i = 0; i < kDraws; ++i) {
    const double x = random.Normal();
    sum += x;
    sum_sq += x * x;
  }
  const double mean = sum / kDraws;
  EXPECT_NEAR(mean, 0.0, 0.016);
  EXPECT_NEAR(sum_sq / kDraws - mean * mean, 1.0, 0.023);
}

}  // namespace
}  // namespace identune::analysis
