#include "identune/design/refined_pid.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "identune/analysis/error.h"

namespace identune::design {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

const PidGains kPaperGains(1.5396, 0.5203, 0.01808, 1.6685, 10.0);  // the paper's Table 3, N = 10

TEST(Discretise, CoefficientsFollowTheDocumentedFormulas) {
  const PidCoefficients c = Discretise(kPaperGains, 0.001);
  EXPECT_DOUBLE_EQ(c.bi, 1.5396 * 0.001 / 0.5203);
  EXPECT_DOUBLE_EQ(c.ad, 0.01808 / (0.01808 + 10.0 * 0.001));
  EXPECT_DOUBLE_EQ(c.bd, 1.5396 * 10.0 * c.ad);
  EXPECT_DOUBLE_EQ(c.ao, 0.001 / std::sqrt(0.5203 * 0.01808));
  EXPECT_TRUE(std::isinf(c.umax) && c.umax > 0);
}

TEST(RefinedPid, FirstTwoStepsMatchHandCalculation) {
  RefinedPid pid(kPaperGains, 0.001);
  const PidCoefficients& c = pid.coefficients();
  pid.Reset(0.0);
  // k = 0: r = 1, y = 0: P = Kp b, D = 0, u = P, then I = bi.
  EXPECT_DOUBLE_EQ(pid.Step(1.0, 0.0), 1.5396 * 1.6685);
  EXPECT_DOUBLE_EQ(pid.integral(), c.bi * 1.0);
  // k = 1: y = 0.1: D = -bd 0.1, u = Kp (b - 0.1) + bi + D.
  const double D = -c.bd * 0.1;
  EXPECT_DOUBLE_EQ(pid.Step(1.0, 0.1), 1.5396 * (1.6685 * 1.0 - 0.1) + c.bi + D);
  EXPECT_DOUBLE_EQ(pid.derivative(), D);
}

TEST(RefinedPid, TrackingStopsTheIntegratorWindingUpWhileSaturated) {
  // r = 1, y held at 0, u clamped at 1: the integrator settles where bi + ao (umax - v) = 0,
  // I* = umax - P + bi/ao; without tracking it would grow by bi every sample.
  const PidGains limited(1.0, 0.5, 0.0, 1.0, 10.0, -1.0, 1.0, 0.05);
  RefinedPid pid(limited, 0.001);
  pid.Reset(0.0);
  for (int k = 0; k < 5000; ++k) EXPECT_EQ(pid.Step(1.0, 0.0), 1.0);
  const PidCoefficients& c = pid.coefficients();
  EXPECT_NEAR(pid.integral(), 1.0 - 1.0 + c.bi / c.ao, 1e-9);
  EXPECT_NEAR(pid.integral(), 0.1, 1e-9);  // I* = Kp Tt/Ti, versus 5000 bi = 10 untracked
}

TEST(DiscreteFeedback, IsTheTransferFunctionOfTheAlgorithm) {
  // Drive the algorithm with r = 0 and an impulse in y: u[k] is then the impulse response
  // of -C(z); compare with the filter's own impulse response by long division.
  const PidCoefficients c = Discretise(kPaperGains, 0.001);
  const analysis::DiscreteFilter f = DiscreteFeedback(c);
  RefinedPid pid(c);
  pid.Reset(0.0);
  std::vector<double> h(8, 0.0);  // filter impulse response
  for (std::size_t k = 0; k < h.size(); ++k) {
    double value = k < f.num.size() ? f.num[k] : 0.0;
    for (std::size_t j = 1; j <= k && j < f.den.size(); ++j) value -= f.den[j] * h[k - j];
    h[k] = value / f.den[0];
  }
  for (std::size_t k = 0; k < h.size(); ++k) {
    EXPECT_NEAR(pid.Step(0.0, k == 0 ? 1.0 : 0.0), -h[k], 1e-12) << k;
  }
}

TEST(PidGains, FeedbackTransferFunctionMatchesTheStandardForm) {
  const analysis::TransferFunction C = kPaperGains.Feedback();
  for (const double w : {0.3, 7.0, 250.0}) {
    const std::complex<double> s(0.0, w);
    const std::complex<double> expected =
        1.5396 * (1.0 + 1.0 / (0.5203 * s) + 0.01808 * s / (1.0 + 0.01808 * s / 10.0));
    EXPECT_NEAR(std::abs(C.Evaluate(s) - expected), 0.0, 1e-12 * std::abs(expected)) << w;
  }
  const std::complex<double> s(0.0, 3.0);
  EXPECT_NEAR(std::abs(kPaperGains.SetPoint().Evaluate(s) - 1.5396 * (1.6685 + 1.0 / (0.5203 * s))), 0.0,
              1e-12);
}

TEST(PidGains, PiControllerHasAFirstOrderFeedback) {
  EXPECT_EQ(PidGains(2.0, 1.0, 0.0, 1.0, 10.0).Feedback().order(), 1);
}

TEST(PidGains, RejectsInvalidParametersNamingThem) {
  EXPECT_THAT([] { PidGains(1.0, 0.0, 0.0, 1.0, 10.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("Ti 0 s is not positive")));
  EXPECT_THAT([] { PidGains(1.0, 1.0, 0.0, 1.0, 0.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("N 0 is not positive")));
  EXPECT_THAT([] { PidGains(1.0, 1.0, 0.0, 1.0, 10.0, 5.0, 1.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("umin 5 is not below umax 1")));
  EXPECT_THAT([] { Discretise(PidGains(1.0, 1.0, 0.0, 1.0, 10.0), -1.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("Ts -1 s is not positive")));
}

}  // namespace
}  // namespace identune::design
