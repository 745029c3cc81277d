#include "identune/design/refined_pid.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "identune/analysis/error.h"

namespace identune::design {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

const PidGains kPaperGains(1.5396, 0.5203, 0.01808, 1.6685, 10.0);  // the paper's Table 3, N = 10

// Round gains whose coefficients are computed by hand: Kp 2, Ti 0.5 s, Td 0.1 s, b 0.8,
// N 10 at Ts 0.01 s: bi = 2 * 0.01/0.5 = 0.04, ad = 0.1/(0.1 + 10 * 0.01) = 0.5,
// bd = 2 * 10 * 0.5 = 10, Tt = sqrt(0.5 * 0.1) = 0.2236067977 s, ao = 0.01/Tt = 0.04472135955.
const PidGains kRoundGains(2.0, 0.5, 0.1, 0.8, 10.0);

TEST(Discretize, CoefficientsOfRoundGainsMatchAHandCalculation) {
  const PidCoefficients c = Discretize(kRoundGains, 0.01);
  EXPECT_DOUBLE_EQ(c.Kp, 2.0);
  EXPECT_DOUBLE_EQ(c.b, 0.8);
  EXPECT_DOUBLE_EQ(c.bi, 0.04);
  EXPECT_DOUBLE_EQ(c.ad, 0.5);
  EXPECT_DOUBLE_EQ(c.bd, 10.0);
  EXPECT_NEAR(c.ao, 0.04472135955, 1e-11);
  EXPECT_TRUE(std::isinf(c.umax) && c.umax > 0);
}

TEST(RefinedPid, FirstTwoStepsMatchHandCalculation) {
  RefinedPid pid(kRoundGains, 0.01);
  pid.Reset(0.0);
  // k = 0: r = 1, y = 0: P = 2 * 0.8 = 1.6, D = 0, u = 1.6; then I = 0.04 * 1 = 0.04.
  EXPECT_DOUBLE_EQ(pid.Step(1.0, 0.0), 1.6);
  EXPECT_DOUBLE_EQ(pid.integral(), 0.04);
  // k = 1: y = 0.1: P = 2 (0.8 - 0.1) = 1.4, D = 0.5 * 0 - 10 (0.1 - 0) = -1,
  // u = 1.4 + 0.04 - 1 = 0.44; then I = 0.04 + 0.04 * 0.9 = 0.076.
  EXPECT_DOUBLE_EQ(pid.Step(1.0, 0.1), 0.44);
  EXPECT_DOUBLE_EQ(pid.derivative(), -1.0);
  EXPECT_DOUBLE_EQ(pid.integral(), 0.076);
}

// The discrete algorithm against the continuous controller's analytic step responses,
// sampled. A unit step in y (r = 0) gives u(t) = -Kp (1 + t/Ti + N e^(-N t/Td)); a unit
// step in r (y = 0) gives u(t) = Kp (b + t/Ti). The integral's forward sum is exact at
// t = k h; the backward-difference derivative gives (1 + N h/Td)^-(k+1) for e^(-N k h/Td),
// within N h/Td (1 + 1/(2e)) = 1.2e-4 of it at h = 1e-6 s: tolerance Kp N 1.5e-4.
TEST(RefinedPid, StepResponsesConvergeToTheContinuousController) {
  const double h = 1e-6, Kp = 2.0, Ti = 0.5, Td = 0.1, b = 0.8, N = 10.0;
  RefinedPid feedback(kRoundGains, h), set_point(kRoundGains, h);
  feedback.Reset(0.0);
  set_point.Reset(0.0);
  for (int k = 0; k <= 300000; ++k) {
    const double t = k * h;
    const double u_y = feedback.Step(0.0, 1.0);
    const double u_r = set_point.Step(1.0, 0.0);
    if (k % 1000 != 0) continue;
    ASSERT_NEAR(u_y, -Kp * (1.0 + t / Ti + N * std::exp(-N * t / Td)), Kp * N * 1.5e-4) << k;
    ASSERT_NEAR(u_r, Kp * (b + t / Ti), 1e-9) << k;
  }
}

TEST(RefinedPid, TrackingStopsTheIntegratorWindingUpWhileSaturated) {
  // r = 1, y held at 0, u clamped at 1: the integrator settles where bi + ao (umax - v) = 0,
  // I* = umax - P + bi/ao; without tracking it would grow by bi every sample.
  const PidGains limited(1.0, 0.5, 0.0, 1.0, 10.0, -1.0, 1.0, 0.05);
  RefinedPid pid(limited, 0.001);
  pid.Reset(0.0);
  for (int k = 0; k < 5000; ++k) EXPECT_EQ(pid.Step(1.0, 0.0), 1.0);
  // bi = 1 * 0.001/0.5 = 0.002, ao = 0.001/0.05 = 0.02: I* = bi/ao = 0.1 = Kp Tt/Ti,
  // versus 5000 bi = 10 untracked.
  EXPECT_NEAR(pid.integral(), 0.1, 1e-9);
}

TEST(DiscreteFeedback, IsTheTransferFunctionOfTheAlgorithm) {
  // Drive the algorithm with r = 0 and an impulse in y: u[k] is then the impulse response
  // of -C(z); compare with the filter's own impulse response by long division.
  const PidCoefficients c = Discretize(kPaperGains, 0.001);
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

// refined_pid.h's algorithm with a measurement filter, written from its comment in long
// double and from the gains themselves (not from Discretize's coefficients).
class FilteredReference {
 public:
  FilteredReference(const PidGains& g, long double h)
      : Kp_(g.Kp()), b_(g.b()), Td_(g.Td()), h_(h), umin_(g.umin()), umax_(g.umax()) {
    bi_ = Kp_ * h / g.Ti();
    ao_ = h / g.Tt();
    const long double p = g.filter().Tf / h, sqrt2 = std::sqrt(2.0L);
    if (g.filter().order == 1) {
      f0_ = 1.0L / (1.0L + p);
      f1_ = p * f0_;
      f2_ = 0.0L;
    } else {
      f0_ = 1.0L / (p * p + sqrt2 * p + 1.0L);
      f1_ = (2.0L * p * p + sqrt2 * p) * f0_;
      f2_ = -p * p * f0_;
    }
  }
  void Reset(long double y0) { I_ = D_ = 0.0L, yf_prev_ = yf_prev2_ = y0; }
  long double Step(long double r, long double y) {
    const long double yf = f0_ * y + f1_ * yf_prev_ + f2_ * yf_prev2_;
    D_ = -Kp_ * Td_ * (yf - yf_prev_) / h_;
    const long double v = Kp_ * (b_ * r - yf) + I_ + D_;
    const long double u = std::clamp(v, umin_, umax_);
    I_ += bi_ * (r - yf) + ao_ * (u - v);
    yf_prev2_ = yf_prev_;
    yf_prev_ = yf;
    return u;
  }

 private:
  long double Kp_, b_, Td_, h_, umin_, umax_, bi_ = 0, ao_ = 0, f0_ = 0, f1_ = 0, f2_ = 0;
  long double I_ = 0, D_ = 0, yf_prev_ = 0, yf_prev2_ = 0;
};

// RefinedPid::Step with a measurement filter against the reference above, both reading the
// same y: a loop closed around x' = (u - x)/0.05 s, from a Reset at 0.2, through set-point
// steps that saturate each limit for a few dozen samples, with a fast ripple on y for the
// filter to act on. Double rounding (relative 1.1e-16 per operation on values <= 4, the
// derivative's bd = Kp Td/h = 28 amplifying yf's, the integral accumulating it over 3000
// samples) gives a few 1e-14; tolerance 1e-12 (a wrong coefficient or filter history moves
// u by far more).
TEST(RefinedPid, WithAFilterStepsAsTheFormulasOfItsHeaderInLongDouble) {
  const PidGains limited(1.5396, 0.5203, 0.01808, 1.6685, 10.0, -1.0, 2.0);
  for (const int order : {1, 2}) {
    const PidGains gains = limited.WithFilter({order, 0.004});
    RefinedPid pid(gains, 0.001);
    FilteredReference reference(gains, 0.001L);
    pid.Reset(0.2);
    reference.Reset(0.2L);
    int high = 0, low = 0;
    double x = 0.2;
    for (int k = 0; k < 3000; ++k) {
      const double r = k < 1500 ? 1.0 : -0.6;
      const double y = x + 0.01 * std::sin(1.3 * k);
      const double u = pid.Step(r, y);
      ASSERT_NEAR(u, static_cast<double>(reference.Step(r, y)), 1e-12) << order << " " << k;
      x += 0.001 / 0.05 * (u - x);
      high += u == 2.0 ? 1 : 0;
      low += u == -1.0 ? 1 : 0;
    }
    EXPECT_GT(high, 0) << order;
    EXPECT_GT(low, 0) << order;
  }
}

// The sum of c[k] q^k (a DiscreteFilter's polynomial in q = z^-1).
std::complex<double> PolynomialAt(const std::vector<double>& c, std::complex<double> q) {
  std::complex<double> value = 0.0;
  for (auto k = c.size(); k-- > 0;) value = value * q + c[k];
  return value;
}

// The filtered controller's feedback path: continuous, the form of refined_pid.h by hand
// (1e-12), and sampled, DiscreteFeedback on the unit circle z = e^(j w Ts), converging to it
// as w Ts -> 0. The integral's forward sum and backward Euler (derivative and filter) each
// see s times a factor 1 + O(w Ts), about w Ts/2 in modulus: the PID's terms err by at most
// w Ts/2 (|Kp/(Ti s)| + |Kp Td s|) / |C_PID|, which is <= w Ts/2 for the paper's gains (the
// integral alone as w -> 0), and F by w Ts/2 |dlog F/dlog s| < 0.03 w Ts for Tf = 4 Ts and
// w Tf <= 0.04. Tolerance w Ts, twice that first-order bound. F itself moves C by 4 % (order
// 1) or 6 % (order 2) at w Ts = 0.01 and by 0.4 or 0.6 % at w Ts = 0.001, so a sampled form
// without it would fail at each frequency.
TEST(DiscreteFeedback, WithAFilterApproachesTheContinuousFeedbackWellBelowTheSampleRate) {
  const double Ts = 0.001, Tf = 0.004, Kp = 1.5396, Ti = 0.5203, Td = 0.01808;
  for (const int order : {1, 2}) {
    const PidGains gains = kPaperGains.WithFilter({order, Tf});
    const analysis::TransferFunction C = gains.Feedback();
    const analysis::DiscreteFilter Cz = DiscreteFeedback(Discretize(gains, Ts));
    for (const double wTs : {0.01, 0.003, 0.001}) {
      const std::complex<double> s(0.0, wTs / Ts);
      const std::complex<double> F = order == 1
                                         ? 1.0 / (Tf * s + 1.0)
                                         : 1.0 / (Tf * s * Tf * s + std::sqrt(2.0) * Tf * s + 1.0);
      const std::complex<double> by_hand = Kp * (1.0 + 1.0 / (Ti * s) + Td * s) * F;
      const std::complex<double> continuous = C.Evaluate(s);
      EXPECT_NEAR(std::abs(continuous - by_hand) / std::abs(by_hand), 0.0, 1e-12) << order;
      const std::complex<double> q = std::exp(-s * Ts);
      const std::complex<double> sampled = PolynomialAt(Cz.num, q) / PolynomialAt(Cz.den, q);
      EXPECT_NEAR(std::abs(sampled - continuous) / std::abs(continuous), 0.0, wTs)
          << order << " " << wTs;
    }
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
  EXPECT_NEAR(std::abs(kPaperGains.SetPoint().Evaluate(s) - 1.5396 * (1.6685 + 1.0 / (0.5203 * s))),
              0.0, 1e-12);
}

TEST(PidGains, PiControllerHasAFirstOrderFeedback) {
  EXPECT_EQ(PidGains(2.0, 1.0, 0.0, 1.0, 10.0).Feedback().order(), 1);
}

TEST(CheckSampleTime, RefusesTsNotBelowTiOrWithLimitsTt) {
  EXPECT_NO_THROW(CheckSampleTime(kRoundGains, 0.01));
  EXPECT_THAT([] { CheckSampleTime(kRoundGains, 0.5); },
              ThrowsMessage<InvalidInput>(HasSubstr("Ts 0.5 s is not below Ti 0.5 s")));
  // Tt = 0.05 s below Ti: only a controller with limits has anti-windup to over-correct.
  const PidGains limited(1.0, 0.5, 0.0, 1.0, 10.0, -1.0, 1.0, 0.05);
  const PidGains unlimited(1.0, 0.5, 0.0, 1.0, 10.0, std::nullopt, std::nullopt, 0.05);
  EXPECT_THAT([&] { CheckSampleTime(limited, 0.1); },
              ThrowsMessage<InvalidInput>(HasSubstr("Ts 0.1 s is not below the tracking time Tt")));
  EXPECT_NO_THROW(CheckSampleTime(unlimited, 0.1));
  EXPECT_THAT([] { CheckSampleTime(kRoundGains, 0.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("Ts 0 s is not positive")));
}

TEST(PidGains, RejectsInvalidParametersNamingThem) {
  EXPECT_THAT([] { PidGains(1.0, 0.0, 0.0, 1.0, 10.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("Ti 0 s is not positive")));
  EXPECT_THAT([] { PidGains(1.0, 1.0, 0.0, 1.0, 0.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("N 0 is not positive")));
  EXPECT_THAT([] { PidGains(1.0, 1.0, 0.0, 1.0, 10.0, 5.0, 1.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("umin 5 is not below umax 1")));
  EXPECT_THAT([] { Discretize(PidGains(1.0, 1.0, 0.0, 1.0, 10.0), -1.0); },
              ThrowsMessage<InvalidInput>(HasSubstr("Ts -1 s is not positive")));
}

}  // namespace
}  // namespace identune::design
