#include "identune/analysis/continuous_loop.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "identune/analysis/error.h"
#include "identune/analysis/simulation.h"

namespace identune::analysis {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

const TransferFunction kUnit({1.0}, {1.0});

TEST(SimulateContinuousStep, DelayedIntegratorMatchesTheMethodOfStepsSolution) {
  // L = e^(-s) 2/s in unit feedback: y' = 2 (1 - y(t - 1)). By the method of steps,
  // y = 0 on [0, 1], 2(t-1) on [1, 2] and 2(t-1) - 2(t-2)^2 on [2, 3]. The solution is
  // piecewise quadratic and the step divides the delay, so RK4 reproduces it to rounding.
  const TransferFunction plant({2.0}, {1.0, 0.0}, 1.0);
  const ContinuousStepResponse s = SimulateContinuousStep(plant, kUnit, kUnit, 0.01, 3.0);
  EXPECT_DOUBLE_EQ(s.step_s, 0.01);
  ASSERT_EQ(s.y.size(), 301u);
  for (std::size_t k = 0; k < s.y.size(); ++k) {
    const double t = s.time[k];
    const double expected = t <= 1.0   ? 0.0
                            : t <= 2.0 ? 2 * (t - 1)
                                       : 2 * (t - 1) - 2 * (t - 2) * (t - 2);
    EXPECT_NEAR(s.y[k], expected, 1e-9) << "t = " << t;
    EXPECT_NEAR(s.u[k], 1.0 - expected, 1e-9) << "t = " << t;
  }
}

TEST(SimulateContinuousStep, ChoosesAStepThatDividesTheDeadtime) {
  const TransferFunction plant({1778}, {1, 81.15, 1813}, 0.0188);  // the paper's Eq. 19
  EXPECT_DOUBLE_EQ(SimulateContinuousStep(plant, kUnit, kUnit, 1e-4, 0.1).step_s, 1e-4);
  EXPECT_DOUBLE_EQ(SimulateContinuousStep(plant, kUnit, kUnit, 0.005, 0.1).step_s, 0.0188 / 4);
}

TEST(SimulateContinuousStep, ProportionalLoopWithoutDeadtimeMatchesClosedForm) {
  // G = 1/(s + 1), C = F = 2: y = 2/3 (1 - e^(-3 t)), u = 2 (1 - y).
  const TransferFunction plant({1.0}, {1.0, 1.0});
  const TransferFunction gain({2.0}, {1.0});
  const ContinuousStepResponse s = SimulateContinuousStep(plant, gain, gain, 1e-3, 2.0);
  for (std::size_t k = 0; k < s.y.size(); ++k) {
    const double y = 2.0 / 3.0 * (1.0 - std::exp(-3.0 * s.time[k]));
    EXPECT_NEAR(s.y[k], y, 1e-11);
    EXPECT_NEAR(s.u[k], 2.0 * (1.0 - y), 1e-11);
  }
}

TEST(SimulateContinuousStep, TwoDegreeOfFreedomLoopMatchesItsClosedLoopTransferFunction) {
  // PI with set-point weight on G = 1/(s + 1): Y/R = G F / (1 + G C)
  //   = Kp (b Ti s + 1) / (Ti s^2 + Ti (1 + Kp) s + Kp),
  // whose step response the exact ZOH simulation gives independently (a step is held
  // exactly).
  const double Kp = 1.5, Ti = 0.4, b = 0.6;
  const TransferFunction plant({1.0}, {1.0, 1.0});
  const TransferFunction feedback({Kp * Ti, Kp}, {Ti, 0.0});
  const TransferFunction setpoint({Kp * b * Ti, Kp}, {Ti, 0.0});
  const TransferFunction closed({Kp * b * Ti, Kp}, {Ti, Ti * (1 + Kp), Kp});
  const ContinuousStepResponse s = SimulateContinuousStep(plant, feedback, setpoint, 1e-3, 3.0);
  const std::vector<double> expected = StepResponse(closed, 1e-3, s.y.size());
  for (std::size_t k = 0; k < s.y.size(); ++k) EXPECT_NEAR(s.y[k], expected[k], 1e-10);
  EXPECT_DOUBLE_EQ(s.u[0], Kp * b);  // the set-point path's jump at t = 0
}

TEST(SimulateContinuousStep, ConvergesAtFourthOrderOnADelayedLoop) {
  // G = e^(-0.5 s)/(s + 1) under P control (Kp = 0.5). On [0.5, 1] the plant sees
  // u = 0.5 and y = 0.5 (1 - e^(-(t - 0.5))) exactly; beyond that the error of the RK4
  // steps must fall 16-fold when h halves.
  const TransferFunction plant({1.0}, {1.0, 1.0}, 0.5);
  const TransferFunction gain({0.5}, {1.0});
  const auto at = [&](double h, double t) {
    const ContinuousStepResponse s = SimulateContinuousStep(plant, gain, gain, h, 3.0);
    return s.y[static_cast<std::size_t>(std::lround(t / s.step_s))];
  };
  EXPECT_NEAR(at(0.05, 0.75), 0.5 * (1 - std::exp(-0.25)), 2e-7);
  const double reference = at(0.0025, 3.0);
  const double coarse = std::abs(at(0.1, 3.0) - reference);
  const double fine = std::abs(at(0.05, 3.0) - reference);
  EXPECT_GT(coarse, 1e-9);
  EXPECT_NEAR(coarse / fine, 16.0, 3.0);
}

TEST(SimulateContinuousStep, RejectsControllersWithDeadtimeAndBadSteps) {
  const TransferFunction plant({1.0}, {1.0, 1.0}, 0.1);
  const TransferFunction delayed({1.0}, {1.0}, 0.1);
  EXPECT_THAT([&] { SimulateContinuousStep(plant, delayed, kUnit, 1e-3, 1.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("controller must not have a deadtime")));
  EXPECT_THAT([&] { SimulateContinuousStep(plant, kUnit, kUnit, 0.0, 1.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("step 0 s is not positive")));
  EXPECT_THAT([&] { SimulateContinuousStep(plant, kUnit, kUnit, 0.1, 0.01); },
              ThrowsMessage<InvalidInput>(HasSubstr("shorter than the step")));
  EXPECT_THAT([&] { SimulateContinuousStep(plant, kUnit, kUnit, 1e-9, 100.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("more than 1e+07 steps")));
  const TransferFunction biproper({-1.0, 0.0}, {1.0, 1.0});  // G(inf) = -1
  EXPECT_THAT([&] { SimulateContinuousStep(biproper, kUnit, kUnit, 1e-3, 1.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("ill-posed loop")));
}

}  // namespace
}  // namespace identune::analysis
