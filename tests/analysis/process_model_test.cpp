#include "identune/analysis/process_model.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "identune/analysis/error.h"

namespace identune::analysis {
namespace {

using ::testing::DoubleNear;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(ProcessModel, FirstOrderConvertsToMonicTransferFunction) {
  // 2 e^(-0.1 s)/(0.5 s + 1) = 4 e^(-0.1 s)/(s + 2)
  const TransferFunction g = ProcessModel::FirstOrder(2.0, 0.5, 0.1).ToTransferFunction();
  EXPECT_THAT(g.num(), ElementsAre(4.0));
  EXPECT_THAT(g.den(), ElementsAre(1.0, 2.0));
  EXPECT_DOUBLE_EQ(g.delay_s(), 0.1);
}

TEST(ProcessModel, RecognisesPaperEquation19AsSecondOrder) {
  const ProcessModel model =
      ProcessModel::FromTransferFunction(TransferFunction({1778}, {1, 81.15, 1813}, 0.0188));
  EXPECT_EQ(model.order(), 2);
  EXPECT_DOUBLE_EQ(model.numerator_gain(), 1778.0);
  EXPECT_THAT(model.den(), ElementsAre(1.0, 81.15, 1813.0));
  EXPECT_DOUBLE_EQ(model.theta(), 0.0188);
  // K = 1778/1813 = 0.980695 (hand division, 6 digits).
  EXPECT_THAT(*model.StaticGain(), DoubleNear(0.980695, 5e-7));
  EXPECT_FALSE(model.tau().has_value());
}

TEST(ProcessModel, FirstOrderRoundTripsThroughTransferFunction) {
  const ProcessModel model = ProcessModel::FromTransferFunction(
      TransferFunction({3.0}, {0.25, 1.0}, 0.02));  // 3/(0.25 s + 1)
  EXPECT_EQ(model.order(), 1);
  EXPECT_DOUBLE_EQ(model.numerator_gain(), 3.0);
  EXPECT_DOUBLE_EQ(*model.tau(), 0.25);
  EXPECT_DOUBLE_EQ(*model.StaticGain(), 3.0);
}

TEST(ProcessModel, ThirdOrderKeepsItsCoefficients) {
  const ProcessModel model = ProcessModel::ThirdOrder(6.0, 6.0, 11.0, 6.0, 0.3);
  const TransferFunction g = model.ToTransferFunction();
  EXPECT_THAT(g.den(), ElementsAre(1.0, 6.0, 11.0, 6.0));
  EXPECT_DOUBLE_EQ(*model.StaticGain(), 1.0);
  EXPECT_EQ(ProcessModel::FromTransferFunction(g).order(), 3);
}

TEST(ProcessModel, IntegratingSecondOrderHasNoStaticGain) {
  EXPECT_FALSE(ProcessModel::SecondOrder(1.0, 2.0, 0.0, 0.0).StaticGain().has_value());
}

TEST(ProcessModel, RejectsTransferFunctionWithZeros) {
  EXPECT_THAT(
      [] {
        ProcessModel::FromTransferFunction(TransferFunction({1, 1}, {1, 2, 3}));
      },
      ThrowsMessage<InvalidInput>(HasSubstr("numerator has degree 1")));
}

TEST(ProcessModel, RejectsFourthOrder) {
  EXPECT_THAT(
      [] {
        ProcessModel::FromTransferFunction(TransferFunction({1}, {1, 4, 6, 4, 1}));
      },
      ThrowsMessage<InvalidInput>(HasSubstr("denominator has degree 4")));
}

TEST(ProcessModel, RejectsNonPositiveTimeConstant) {
  EXPECT_THAT([] { ProcessModel::FirstOrder(1.0, 0.0, 0.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("tau 0 s is not positive")));
  EXPECT_THAT(
      [] {
        ProcessModel::FromTransferFunction(TransferFunction({1}, {1, -2}));
      },
      ThrowsMessage<InvalidInput>(HasSubstr("no positive time constant")));
}

TEST(ProcessModel, RejectsNegativeDeadtime) {
  EXPECT_THAT([] { ProcessModel::SecondOrder(1.0, 1.0, 1.0, -0.5); },
              ThrowsMessage<InvalidInput>(HasSubstr("theta -0.5 s is negative")));
}

}  // namespace
}  // namespace identune::analysis
