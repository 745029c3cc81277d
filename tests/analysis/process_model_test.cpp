#include "identune/analysis/process_model.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <vector>

#include "identune/analysis/error.h"
#include "identune/analysis/input_map.h"
#include "identune/analysis/process_structure.h"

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

TEST(ProcessModel, FirstOrderIntegratingIncludesTheIntegratorInItsTransferFunction) {
  // 0.8 e^(-0.01 s)/(s (0.05 s + 1)) = 16 e^(-0.01 s)/(s^2 + 20 s)
  const ProcessModel model = ProcessModel::FirstOrderIntegrating(0.8, 0.05, 0.01);
  const TransferFunction g = model.ToTransferFunction();
  EXPECT_THAT(g.num(), ElementsAre(DoubleNear(16.0, 1e-12)));
  EXPECT_THAT(g.den(), ElementsAre(1.0, DoubleNear(20.0, 1e-12), 0.0));
  EXPECT_EQ(model.structure().Code(), "P1DI");
  EXPECT_EQ(model.order(), 1);
  EXPECT_TRUE(model.integrating());
  EXPECT_DOUBLE_EQ(*model.tau(), 0.05);
  EXPECT_FALSE(model.StaticGain().has_value());
  EXPECT_TRUE(model.input().IsIdentity());
  const ProcessModel biased = model.WithInput(InputMap{2.3, std::nullopt});
  EXPECT_DOUBLE_EQ(biased.input().offset, 2.3);
  EXPECT_DOUBLE_EQ(biased.input()(3.0), 3.0 - 2.3);
  EXPECT_THAT(biased.ToTransferFunction().den(), ElementsAre(1.0, DoubleNear(20.0, 1e-12), 0.0));
}

TEST(ProcessModel, PureIntegratorAndSecondOrderIntegrator) {
  const ProcessModel p0di = ProcessModel::Integrating(1.5, 0.02);
  EXPECT_THAT(p0di.ToTransferFunction().num(), ElementsAre(1.5));
  EXPECT_THAT(p0di.den(), ElementsAre(1.0, 0.0));
  EXPECT_EQ(p0di.order(), 0);
  EXPECT_FALSE(p0di.tau().has_value());
  const ProcessModel p2di = ProcessModel::SecondOrderIntegrating(600.0, 80.0, 1200.0, 0.01);
  EXPECT_THAT(p2di.den(), ElementsAre(1.0, 80.0, 1200.0, 0.0));
  EXPECT_EQ(p2di.ToTransferFunction().order(), 3);
  EXPECT_FALSE(p2di.StaticGain().has_value());
  EXPECT_THAT([] { ProcessModel::Integrating(0.0, 0.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("K is 0")));
}

TEST(ProcessModel, FirstOrderWithZeroIsBiproper) {
  // 2 (0.3 s + 1)/(0.1 s + 1) = (6 s + 20)/(s + 10); a zero in the right half plane too.
  const ProcessModel model = ProcessModel::FirstOrderWithZero(2.0, 0.3, 0.1, 0.0135);
  const TransferFunction g = model.ToTransferFunction();
  EXPECT_THAT(g.num(), ElementsAre(DoubleNear(6.0, 1e-12), DoubleNear(20.0, 1e-12)));
  EXPECT_THAT(g.den(), ElementsAre(1.0, DoubleNear(10.0, 1e-12)));
  EXPECT_NEAR(*model.Tz(), 0.3, 1e-15);
  EXPECT_DOUBLE_EQ(*model.StaticGain(), 2.0);
  const ProcessModel nmp = ProcessModel::FirstOrderWithZero(2.0, -0.3, 0.1, 0.0);
  ASSERT_EQ(nmp.ToTransferFunction().Zeros().size(), 1u);
  EXPECT_NEAR(nmp.ToTransferFunction().Zeros()[0].real(), 1.0 / 0.3, 1e-12);
}

TEST(ProcessModel, SecondAndThirdOrderWithZeroKeepTheirCoefficients) {
  const ProcessModel p2dz = ProcessModel::SecondOrderWithZero(-20.0, 400.0, 50.0, 400.0, 0.01);
  EXPECT_THAT(p2dz.num(), ElementsAre(-20.0, 400.0));
  EXPECT_THAT(p2dz.den(), ElementsAre(1.0, 50.0, 400.0));
  EXPECT_DOUBLE_EQ(*p2dz.StaticGain(), 1.0);
  EXPECT_EQ(p2dz.structure().Code(), "P2DZ");
  const ProcessModel p3dz = ProcessModel::ThirdOrderWithZero(3.0, 6.0, 6.0, 11.0, 6.0, 0.3);
  EXPECT_THAT(p3dz.ToTransferFunction().num(), ElementsAre(3.0, 6.0));
  EXPECT_EQ(p3dz.order(), 3);
}

TEST(ProcessModel, ReadsATransferFunctionAsEachOfTheNineStructures) {
  const std::vector<ProcessModel> models = {
      ProcessModel::FirstOrder(2.0, 0.5, 0.1),
      ProcessModel::SecondOrder(1778, 81.15, 1813, 0.0188),
      ProcessModel::ThirdOrder(6.0, 6.0, 11.0, 6.0, 0.3),
      ProcessModel::FirstOrderWithZero(2.0, -0.3, 0.1, 0.0135),
      ProcessModel::SecondOrderWithZero(80.0, 400.0, 50.0, 400.0, 0.01),
      ProcessModel::ThirdOrderWithZero(3.0, 6.0, 6.0, 11.0, 6.0, 0.3),
      ProcessModel::Integrating(1.5, 0.02),
      ProcessModel::FirstOrderIntegrating(0.8, 0.05, 0.01),
      ProcessModel::SecondOrderIntegrating(600.0, 80.0, 1200.0, 0.01)};
  ASSERT_EQ(models.size(), AllProcessStructures().size());
  for (std::size_t i = 0; i < models.size(); ++i) {
    const ProcessStructure structure = AllProcessStructures()[i];
    ASSERT_EQ(models[i].structure(), structure);
    const TransferFunction g = models[i].ToTransferFunction();
    const ProcessModel back = ProcessModel::FromTransferFunction(g, structure);
    EXPECT_EQ(back.structure(), structure);
    EXPECT_THAT(back.num(), ::testing::Pointwise(DoubleNear(1e-12), models[i].num()))
        << structure.Code();
    EXPECT_THAT(back.den(), ::testing::Pointwise(DoubleNear(1e-12), models[i].den()))
        << structure.Code();
    EXPECT_EQ(back.theta(), models[i].theta());
  }
}

TEST(ProcessModel, RefusesATransferFunctionNotOfTheNamedStructure) {
  const TransferFunction lag({4.0}, {1.0, 2.0}, 0.1);
  EXPECT_THAT([&] { ProcessModel::FromTransferFunction(lag, {1, false, true}); },
              ThrowsMessage<InvalidInput>(HasSubstr("denominator has degree 1; a P1DI model")));
  EXPECT_THAT([&] { ProcessModel::FromTransferFunction(lag, {0, false, false}); },
              ThrowsMessage<InvalidInput>(HasSubstr("P0D is not a process-model structure")));
  const TransferFunction no_integrator({4.0}, {1.0, 2.0, 1.0});
  EXPECT_THAT([&] { ProcessModel::FromTransferFunction(no_integrator, {1, false, true}); },
              ThrowsMessage<InvalidInput>(HasSubstr("a P1DI model has a pole at s = 0")));
  EXPECT_THAT([&] { ProcessModel::FromTransferFunction(TransferFunction({1, 1}, {1, 2, 3}), {2, false, false}); },
              ThrowsMessage<InvalidInput>(HasSubstr("numerator has degree 1; a P2D model has degree 0")));
  EXPECT_THAT([&] { ProcessModel::Integrating(1.0, 0.0).WithInput(InputMap{std::nan(""), std::nullopt}); },
              ThrowsMessage<InvalidInput>(HasSubstr("offset")));
}

}  // namespace
}  // namespace identune::analysis
