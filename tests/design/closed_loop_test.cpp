#include "identune/design/closed_loop.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "identune/analysis/continuous_loop.h"
#include "identune/analysis/error.h"

namespace identune::design {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(SimulateClosedLoop, MatchesAHandWrittenSampledLoopWithWholeSampleDelay) {
  // K/(tau s + 1) with a deadtime of 3 samples, sampled exactly:
  //   y[k+1] = a y[k] + K (1 - a) u[k-3], a = e^(-Ts/tau),
  // and a PI controller with b = 1 written out here: u = Kp (r - y) + I, I += bi (r - y).
  const double K = 2.0, tau = 0.05, Ts = 0.001, Kp = 0.8, Ti = 0.06;
  const analysis::TransferFunction plant({K}, {tau, 1.0}, 3 * Ts);
  ClosedLoopOptions options;
  options.Ts = Ts;
  options.horizon_s = 0.5;
  const ClosedLoopResponse response =
      SimulateClosedLoop(plant, PidGains(Kp, Ti, 0.0, 1.0, 10.0), options);
  const double a = std::exp(-Ts / tau), bi = Kp * Ts / Ti;
  std::vector<double> u_history;
  double y = 0.0, I = 0.0;
  for (std::size_t k = 0; k < response.y.size(); ++k) {
    ASSERT_NEAR(response.y[k], y, 1e-12) << k;
    const double u = Kp * (1.0 - y) + I;
    I += bi * (1.0 - y);
    ASSERT_NEAR(response.u[k], u, 1e-12) << k;
    u_history.push_back(u);
    const double delayed = k >= 3 ? u_history[k - 3] : 0.0;
    y = a * y + K * (1.0 - a) * delayed;
  }
  ASSERT_TRUE(response.step.has_value());
  double ise = 0.0;
  for (const double e : response.e) ise += Ts * e * e;
  EXPECT_NEAR(response.ise, ise, 1e-15);
  EXPECT_NEAR(response.y.back(), 1.0, 1e-3);  // integral action removes the error
}

TEST(SimulateClosedLoop, PaperLoopTracksAStepWithExactDeadtime) {
  const analysis::TransferFunction plant({1778}, {1, 81.15, 1813}, 0.0188);
  const PidGains paper(1.5396, 0.5203, 0.01808, 1.6685, 10.0);
  const ClosedLoopResponse response = SimulateClosedLoop(plant, paper, {});
  ASSERT_EQ(response.y.size(), 2000u);
  EXPECT_NEAR(response.y.back(), 1.0, 0.01);
  EXPECT_EQ(response.y[18], 0.0);  // nothing arrives before the 18.8-sample deadtime
  EXPECT_GT(response.y[19], 0.0);
}

TEST(SimulateWithoutController, FeedsTheInverseStaticGainAndSettlesAtTheReference) {
  const analysis::TransferFunction plant({1778}, {1, 81.15, 1813}, 0.0188);
  const ClosedLoopResponse response = SimulateWithoutController(plant, {});
  EXPECT_NEAR(response.u.front(), 1813.0 / 1778.0, 1e-12);
  EXPECT_NEAR(response.y.back(), 1.0, 1e-6);
}

TEST(SimulateClosedLoop, MeasurementNoiseIsSeededAndReachesTheInput) {
  const analysis::TransferFunction plant({1778}, {1, 81.15, 1813}, 0.0188);
  const PidGains gains(1.0, 0.5, 0.0, 1.0, 10.0);
  ClosedLoopOptions options;
  options.noise_sd = 0.01;
  const ClosedLoopResponse a = SimulateClosedLoop(plant, gains, options);
  const ClosedLoopResponse b = SimulateClosedLoop(plant, gains, options);
  const ClosedLoopResponse clean = SimulateClosedLoop(plant, gains, {});
  EXPECT_EQ(a.u, b.u);
  // u[0] = Kp (b r - y_measured) + 0 = 1 - n[0]: noise of sd 0.01 moves it.
  EXPECT_NE(a.u[0], clean.u[0]);
  EXPECT_NEAR(a.u[0], clean.u[0], 0.05);
  EXPECT_EQ(a.y[0], 0.0);  // the plant output itself is noise-free
}

TEST(SimulateClosedLoop, LoadDisturbanceIsRejectedByIntegralAction) {
  const analysis::TransferFunction plant({2.0}, {0.05, 1.0}, 0.003);
  ClosedLoopOptions options;
  options.horizon_s = 3.0;
  options.load_disturbance = 0.5;
  options.load_disturbance_time_s = 1.0;
  const ClosedLoopResponse r =
      SimulateClosedLoop(plant, PidGains(0.8, 0.06, 0.0, 1.0, 10.0), options);
  const std::size_t just_after = static_cast<std::size_t>(1.01 / options.Ts);
  EXPECT_GT(std::abs(r.e[just_after]), 0.05);  // the disturbance pushes the output away
  EXPECT_NEAR(r.y.back(), 1.0, 1e-3);          // and the integrator brings it back
  EXPECT_NEAR(r.u.back(), 0.5 - 0.5, 1e-3);    // u settles at r/K - d = 0.5 - 0.5
}

TEST(SimulateClosedLoop, DelayedIntegratorLoopConvergesToTheContinuousSolution) {
  // L = e^(-s) 2/s in unit feedback (P controller, Kp = 1): the continuous loop's step
  // response is y = 2(t-1) on [1, 2) and 2(t-1) - 2(t-2)^2 on [2, 3]. The sampled-data loop
  // holds u over each sample, so on [1, 2) it is exact, and on [2, 3] it differs by O(Ts):
  // a staircase instead of the ramp fed back (2 Ts (t - 2) at most). Halving Ts halves it.
  // (The continuous loop itself is reproduced to 1e-9 by analysis/continuous_loop.h.)
  const analysis::TransferFunction plant({2.0}, {1.0, 0.0}, 1.0);
  const PidGains proportional(1.0, std::numeric_limits<double>::infinity(), 0.0, 1.0, 10.0);
  auto worst_error = [&](double Ts, double* exact_part) {
    ClosedLoopOptions options;
    options.Ts = Ts;
    options.horizon_s = 3.0;
    const ClosedLoopResponse r = SimulateClosedLoop(plant, proportional, options);
    double worst = 0.0;
    *exact_part = 0.0;
    for (std::size_t k = 0; k < r.y.size(); ++k) {
      const double t = r.time[k];
      if (t < 1.0) continue;
      const double y = t < 2.0 ? 2 * (t - 1) : 2 * (t - 1) - 2 * (t - 2) * (t - 2);
      if (t < 2.0 - Ts / 2) {
        *exact_part = std::max(*exact_part, std::abs(r.y[k] - y));
      } else {
        worst = std::max(worst, std::abs(r.y[k] - y));
      }
    }
    return worst;
  };
  double exact_coarse = 0.0, exact_fine = 0.0;
  const double coarse = worst_error(0.01, &exact_coarse);
  const double fine = worst_error(0.005, &exact_fine);
  EXPECT_LT(exact_coarse, 1e-9);
  EXPECT_LT(exact_fine, 1e-9);
  EXPECT_LE(coarse, 2 * 0.01 * 1.0 + 1e-9);
  EXPECT_NEAR(fine / coarse, 0.5, 0.02);
}

TEST(SimulateClosedLoop, PaperLoopConvergesToTheContinuousLoopAsTsFalls) {
  // The paper's Eq. 19 plant under its Table 3 controller. The sampled-data loop (ZOH,
  // backward-difference integral, filtered derivative) approximates the analogue loop
  // u = F r - C y to first order in Ts; the continuous loop is integrated independently
  // (analysis/continuous_loop.h, RK4 at 0.1 ms, error far below the differences here).
  const analysis::TransferFunction plant({1778}, {1, 81.15, 1813}, 0.0188);
  const PidGains paper(1.5396, 0.5203, 0.01808, 1.6685, 10.0);
  const analysis::ContinuousStepResponse analogue =
      analysis::SimulateContinuousStep(plant, paper.Feedback(), paper.SetPoint(), 1e-4, 1.0);
  auto worst_difference = [&](double Ts) {
    ClosedLoopOptions options;
    options.Ts = Ts;
    options.horizon_s = 1.0;
    const ClosedLoopResponse sampled = SimulateClosedLoop(plant, paper, options);
    const auto stride = static_cast<std::size_t>(std::lround(Ts / analogue.step_s));
    double worst = 0.0;
    for (std::size_t k = 0; k < sampled.y.size(); ++k) {
      worst = std::max(worst, std::abs(sampled.y[k] - analogue.y[k * stride]));
    }
    return worst;
  };
  const double coarse = worst_difference(0.002), fine = worst_difference(0.001);
  const double finer = worst_difference(0.0005);
  EXPECT_LT(finer, 0.02);  // 2 % of the step at the paper's 1 kHz halved
  EXPECT_NEAR(fine / coarse, 0.5, 0.1);
  EXPECT_NEAR(finer / fine, 0.5, 0.1);
}

TEST(ClosedLoopOptions, RejectsReferenceOfTheWrongLength) {
  ClosedLoopOptions options;
  options.reference = std::vector<double>(10, 1.0);
  EXPECT_THAT(
      [&] {
        SimulateWithoutController(analysis::TransferFunction({1}, {1, 1}), options);
      },
      ThrowsMessage<InvalidInput>(HasSubstr("reference has 10 samples, the horizon 2000")));
}

}  // namespace
}  // namespace identune::design
