#include "identune/ident/io_data.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "identune/analysis/error.h"

namespace identune::ident {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

std::vector<double> Ramp(std::size_t n, double start, double step) {
  std::vector<double> values(n);
  for (std::size_t k = 0; k < n; ++k) values[k] = start + static_cast<double>(k) * step;
  return values;
}

TEST(IoData, KeepsSamplesAndDerivesTsAndDurationFromTime) {
  const IoData data(Ramp(10, 2.0, 0.5), Ramp(10, 0.0, 1.0), Ramp(10, 10.0, -1.0), 0.5);
  EXPECT_EQ(data.size(), 10U);
  EXPECT_DOUBLE_EQ(data.Ts(), 0.5);
  EXPECT_DOUBLE_EQ(data.duration_s(), 4.5);
  EXPECT_DOUBLE_EQ(data.time().front(), 2.0);
  EXPECT_DOUBLE_EQ(data.u()[3], 3.0);
  EXPECT_DOUBLE_EQ(data.y()[9], 1.0);
}

TEST(IoData, ReportsTsOfTheTimeVectorNotTheNominalTs) {
  // The nominal Ts is 0.5 % off; the time vector is the measurement and wins.
  const IoData data(Ramp(20, 0.0, 0.01), Ramp(20, 0.0, 1.0), Ramp(20, 0.0, 1.0), 0.01005);
  EXPECT_NEAR(data.Ts(), 0.01, 1e-15);
}

TEST(IoData, KeepsNamesAndUnits) {
  const IoData data(Ramp(10, 0.0, 1.0), Ramp(10, 0.0, 1.0), Ramp(10, 0.0, 1.0), 1.0,
                    {.time_name = "t",
                     .input_name = "volts",
                     .output_name = "speed",
                     .input_unit = "V",
                     .output_unit = "rad/s"});
  EXPECT_EQ(data.time_name(), "t");
  EXPECT_EQ(data.input_name(), "volts");
  EXPECT_EQ(data.output_name(), "speed");
  EXPECT_EQ(data.input_unit(), "V");
  EXPECT_EQ(data.output_unit(), "rad/s");
}

TEST(IoData, DefaultsNamesToTimeUAndYWithoutUnits) {
  const IoData data = IoData::FromSamples(Ramp(10, 0.0, 1.0), Ramp(10, 0.0, 1.0), 1.0);
  EXPECT_EQ(data.time_name(), "time");
  EXPECT_EQ(data.input_name(), "u");
  EXPECT_EQ(data.output_name(), "y");
  EXPECT_TRUE(data.input_unit().empty());
  EXPECT_TRUE(data.output_unit().empty());
}

TEST(IoData, FromSamplesTimesSampleKAtKTimesTs) {
  const IoData data =
      IoData::FromSamples(Ramp(12, 1.0, 1.0), Ramp(12, 5.0, 1.0), 0.25, {.input_name = "v"});
  ASSERT_EQ(data.size(), 12U);
  EXPECT_DOUBLE_EQ(data.time()[0], 0.0);
  EXPECT_DOUBLE_EQ(data.time()[4], 1.0);
  EXPECT_DOUBLE_EQ(data.time()[11], 2.75);
  EXPECT_DOUBLE_EQ(data.Ts(), 0.25);
  EXPECT_DOUBLE_EQ(data.duration_s(), 2.75);
  EXPECT_EQ(data.input_name(), "v");
}

TEST(IoData, AcceptsExactlyTheMinimumNumberOfSamples) {
  EXPECT_EQ(IoData::kMinSamples, 10U);
  const IoData data = IoData::FromSamples(Ramp(10, 0.0, 1.0), Ramp(10, 0.0, 1.0), 1.0);
  EXPECT_EQ(data.size(), 10U);
}

TEST(IoData, RejectsFewerThanTheMinimumNumberOfSamples) {
  EXPECT_THAT([] { IoData(Ramp(4, 0.0, 1.0), Ramp(4, 0.0, 1.0), Ramp(4, 0.0, 1.0), 1.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("too few samples: 4, at least 10 are needed")));
  EXPECT_THAT([] { IoData::FromSamples(Ramp(9, 0.0, 1.0), Ramp(9, 0.0, 1.0), 1.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("too few samples: 9")));
}

TEST(IoData, RejectsSignalsOfDifferentLengths) {
  EXPECT_THAT([] { IoData(Ramp(12, 0.0, 1.0), Ramp(11, 0.0, 1.0), Ramp(12, 0.0, 1.0), 1.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("time has 12 samples, u 11, y 12")));
  EXPECT_THAT([] { IoData::FromSamples(Ramp(12, 0.0, 1.0), Ramp(13, 0.0, 1.0), 1.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("differ in length")));
}

TEST(IoData, RejectsNonFiniteValuesNamingSignalAndIndex) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u = Ramp(10, 0.0, 1.0);
  u[3] = nan;
  EXPECT_THAT([&] { IoData::FromSamples(u, Ramp(10, 0.0, 1.0), 1.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("u[3] is nan")));
  std::vector<double> y = Ramp(10, 0.0, 1.0);
  y[9] = -inf;
  EXPECT_THAT(
      [&] { IoData::FromSamples(Ramp(10, 0.0, 1.0), y, 1.0); },
      ThrowsMessage<InvalidInput>(HasSubstr("y[9] is -inf: every value must be a finite number")));
  std::vector<double> time = Ramp(10, 0.0, 1.0);
  time[0] = nan;
  EXPECT_THAT([&] { IoData(time, Ramp(10, 0.0, 1.0), Ramp(10, 0.0, 1.0), 1.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("time[0] is nan")));
}

TEST(IoData, RejectsTimeThatRepeatsOrDecreases) {
  std::vector<double> time = Ramp(10, 0.0, 0.5);
  time[5] = time[4];
  EXPECT_THAT([&] { IoData(time, Ramp(10, 0.0, 1.0), Ramp(10, 0.0, 1.0), 0.5); },
              ThrowsMessage<InvalidInput>(
                  HasSubstr("not strictly increasing: time[5] = 2 is not greater than "
                            "time[4] = 2")));
  time = Ramp(10, 0.0, 0.5);
  time[7] = 1.0;
  EXPECT_THAT([&] { IoData(time, Ramp(10, 0.0, 1.0), Ramp(10, 0.0, 1.0), 0.5); },
              ThrowsMessage<InvalidInput>(HasSubstr("time[7] = 1 is not greater")));
}

TEST(IoData, RejectsNonUniformSampling) {
  std::vector<double> time = Ramp(20, 0.0, 0.001);
  for (std::size_t k = 12; k < time.size(); ++k) time[k] += 0.002;  // one step of 0.003
  EXPECT_THAT([&] { IoData(time, Ramp(20, 0.0, 1.0), Ramp(20, 0.0, 1.0), 0.001); },
              ThrowsMessage<InvalidInput>(
                  HasSubstr("sampling is not uniform: step time[12] - time[11] = 0.003 s differs "
                            "from the median step 0.001 s by more than 1 %")));
}

TEST(IoData, AcceptsJitterWithinOnePercentOfTheMedianStep) {
  std::vector<double> time = Ramp(20, 0.0, 1.0);
  for (std::size_t k = 0; k < time.size(); k += 2) time[k] += 0.004;  // steps 0.996, 1.004
  const IoData data(time, Ramp(20, 0.0, 1.0), Ramp(20, 0.0, 1.0), 1.0);
  EXPECT_NEAR(data.Ts(), 1.0, 0.001);
}

TEST(IoData, RejectsTsThatIsNotPositiveAndFinite) {
  for (const double Ts : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(),
                          std::numeric_limits<double>::infinity()}) {
    EXPECT_THAT([&] { IoData(Ramp(10, 0.0, 1.0), Ramp(10, 0.0, 1.0), Ramp(10, 0.0, 1.0), Ts); },
                ThrowsMessage<InvalidInput>(HasSubstr("Ts must be positive and finite")))
        << "Ts = " << Ts;
    EXPECT_THAT([&] { IoData::FromSamples(Ramp(10, 0.0, 1.0), Ramp(10, 0.0, 1.0), Ts); },
                ThrowsMessage<InvalidInput>(HasSubstr("Ts must be positive and finite")))
        << "Ts = " << Ts;
  }
}

TEST(IoData, RejectsTsInconsistentWithTheTimeVector) {
  EXPECT_THAT([] { IoData(Ramp(10, 0.0, 0.01), Ramp(10, 0.0, 1.0), Ramp(10, 0.0, 1.0), 0.0102); },
              ThrowsMessage<InvalidInput>(
                  HasSubstr("Ts 0.0102 s is inconsistent with the time vector, whose mean step "
                            "is 0.01 s")));
}

TEST(IoData, IsACopyableValue) {
  const IoData original =
      IoData::FromSamples({1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, {0, 0, 0, 0, 0, 1, 1, 1, 1, 1}, 0.1);
  const IoData copy = original;  // NOLINT(performance-unnecessary-copy-initialization)
  EXPECT_THAT(copy.y(), ElementsAre(0, 0, 0, 0, 0, 1, 1, 1, 1, 1));
  EXPECT_DOUBLE_EQ(copy.Ts(), original.Ts());
}

}  // namespace
}  // namespace identune::ident
