#include "identune/ident/excitation.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "identune/analysis/error.h"

namespace identune::ident {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(MultiLevelSteps, HoldsEachLevelWithinTheRangeForTheHoldTime) {
  ExcitationOptions options;  // 1 ms, 10 s, 0..5, 0.2 s
  const auto u = MultiLevelSteps(options);
  ASSERT_EQ(u.size(), 10001u);
  std::set<double> levels;
  for (std::size_t k = 0; k < u.size(); ++k) {
    EXPECT_GE(u[k], 0.0);
    EXPECT_LT(u[k], 5.0);
    if (k % 200 != 0) {
      EXPECT_EQ(u[k], u[k - 1]) << k;
    }
    levels.insert(u[k]);
  }
  EXPECT_EQ(levels.size(), 51u);  // 50 full holds and the final sample's new level
}

TEST(MultiLevelSteps, SameSeedGivesSameSignalAndOtherSeedAnother) {
  ExcitationOptions options;
  const auto a = MultiLevelSteps(options);
  const auto b = MultiLevelSteps(options);
  options.seed = 2;
  const auto c = MultiLevelSteps(options);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(Prbs, IsAMaximumLengthSequenceOfPeriod32767) {
  ExcitationOptions options;
  options.Ts = 1.0;
  options.hold_s = 1.0;
  options.duration_s = 2 * 32767;
  options.low = -1.0;
  options.high = 1.0;
  const auto u = Prbs(options);
  int ones = 0;
  for (std::size_t k = 0; k < 32767; ++k) {
    EXPECT_EQ(u[k], u[k + 32767]);
    if (u[k] > 0) ++ones;
  }
  EXPECT_EQ(ones, 16384);  // an m-sequence has one more 1 than 0s per period
  // Run property of m-sequences: 2^14 runs per period, so 32767 - 16384 equal neighbours.
  int equal = 0;
  for (std::size_t k = 0; k < 32767; ++k) equal += u[k] == u[k + 1] ? 1 : 0;
  EXPECT_EQ(equal, 16383);
}

TEST(ExcitationOptions, RejectsHoldShorterThanSampleTime) {
  ExcitationOptions options;
  options.hold_s = 0.0001;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("hold 0.0001 s is shorter than Ts 0.001 s"));
  EXPECT_THAT([&] { MultiLevelSteps(options); }, ThrowsMessage<InvalidInput>(HasSubstr("hold")));
}

TEST(ExcitationOptions, RejectsEmptyLevelRange) {
  ExcitationOptions options;
  options.low = 5.0;
  EXPECT_THAT([&] { Prbs(options); },
              ThrowsMessage<InvalidInput>(HasSubstr("levels 5:5 are not finite with low < high")));
}

TEST(AddGaussianNoise, HasTheRequestedStandardDeviationAndIsReproducible) {
  std::vector<double> a(200000, 1.0), b(200000, 1.0);
  AddGaussianNoise(a, 0.02, 1);
  AddGaussianNoise(b, 0.02, 1);
  EXPECT_EQ(a, b);
  double mean = 0.0, square = 0.0;
  for (const double v : a) mean += v;
  mean /= static_cast<double>(a.size());
  for (const double v : a) square += (v - mean) * (v - mean);
  const double sd = std::sqrt(square / static_cast<double>(a.size() - 1));
  // Sample sd of 2e5 normals: relative standard error 1/sqrt(2 n) = 0.16 %; allow 1 %.
  EXPECT_NEAR(sd, 0.02, 0.0002);
  EXPECT_NEAR(mean, 1.0, 5 * 0.02 / std::sqrt(200000.0));
}

TEST(AddGaussianNoise, RejectsNegativeStandardDeviation) {
  std::vector<double> y(3, 0.0);
  EXPECT_THAT([&] { AddGaussianNoise(y, -1.0, 1); },
              ThrowsMessage<InvalidInput>(HasSubstr("noise standard deviation -1")));
}

}  // namespace
}  // namespace identune::ident
