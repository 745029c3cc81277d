#include "identune/design/closed_loop.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "identune/analysis/continuous_loop.h"
#include "identune/analysis/error.h"
#include "identune/analysis/random.h"
#include "identune/analysis/simulation.h"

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

// A static plant y = D u closes an algebraic loop with the controller's proportional part;
// with a PI controller (b = 1, r = 1) the sample equation, solved by hand, gives
//   u[k] = (Kp + I[k]) / (1 + Kp D),  y[k] = D u[k],  I[k+1] = I[k] + bi (1 - y[k]),
// so y[k] = 1 - (1 - a Kp) rho^k with a = D/(1 + Kp D), rho = 1 - bi a. Here D = 2,
// Kp = 0.5, bi = 0.5 * 0.01/0.1 = 0.05: a = 1, y[k] = 1 - 0.5 * 0.95^k (y[0] = 0.5,
// y[1] = 0.525 by hand). Tolerance: rounding over 200 samples.
TEST(SimulateClosedLoop, StaticPlantWithPiControllerFollowsTheClosedForm) {
  const analysis::TransferFunction plant({2.0}, {1.0});
  ClosedLoopOptions options;
  options.Ts = 0.01;
  options.horizon_s = 2.0;
  const ClosedLoopResponse response =
      SimulateClosedLoop(plant, PidGains(0.5, 0.1, 0.0, 1.0, 10.0), options);
  ASSERT_EQ(response.y.size(), 200u);
  for (std::size_t k = 0; k < response.y.size(); ++k) {
    const double expected = 1.0 - 0.5 * std::pow(0.95, static_cast<double>(k));
    ASSERT_NEAR(response.y[k], expected, 1e-13) << k;
    ASSERT_NEAR(response.u[k], expected / 2.0, 1e-13) << k;
  }
}

// G = (s + 3)/(s + 1) = 1 + 2/(s + 1) without deadtime and a P controller Kp = 2 (b = 1):
// with x the state of 2/(s + 1)'s realisation x' = -x + u, y = 2 x + u, the ZOH gives
// x[k+1] = phi x + gamma u (phi = e^-Ts, gamma = 1 - phi), and u = 2 (1 - 2 x - u) solves to
// u = 2 (1 - 2 x)/3, so x[k] = (2/7)(1 - lambda^k), lambda = phi - 4 gamma/3, and
// y[k] = 2/3 + (2/3) x[k], settling at Kp G(0)/(1 + Kp G(0)) = 6/7. Tolerance: rounding.
TEST(SimulateClosedLoop, BiproperPlantWithoutDeadtimeWithPControllerFollowsTheClosedForm) {
  const analysis::TransferFunction plant({1.0, 3.0}, {1.0, 1.0});
  ClosedLoopOptions options;
  options.Ts = 0.1;
  options.horizon_s = 3.0;
  const double inf = std::numeric_limits<double>::infinity();
  const ClosedLoopResponse response =
      SimulateClosedLoop(plant, PidGains(2.0, inf, 0.0, 1.0, 10.0), options);
  const double phi = std::exp(-0.1), gamma = 1.0 - phi, lambda = phi - 4.0 * gamma / 3.0;
  for (std::size_t k = 0; k < response.y.size(); ++k) {
    const double x = 2.0 / 7.0 * (1.0 - std::pow(lambda, static_cast<double>(k)));
    ASSERT_NEAR(response.y[k], 2.0 / 3.0 + 2.0 / 3.0 * x, 1e-13) << k;
    ASSERT_NEAR(response.u[k], 2.0 * (1.0 - 2.0 * x) / 3.0, 1e-13) << k;
  }
  EXPECT_NEAR(response.y.back(), 6.0 / 7.0, 1e-3);
}

// y = 2 u under P control Kp = 10 would need u = 10/21; the limit 0.3 holds it there, so
// y = 0.6 and the controller's v = 10 (1 - 0.6) = 4 is indeed above the limit.
TEST(SimulateClosedLoop, StaticPlantSaturatesAtTheConsistentLimit) {
  const double inf = std::numeric_limits<double>::infinity();
  const ClosedLoopResponse response = SimulateClosedLoop(
      analysis::TransferFunction({2.0}, {1.0}), PidGains(10.0, inf, 0.0, 1.0, 10.0, -0.3, 0.3), {});
  for (std::size_t k = 0; k < response.y.size(); ++k) {
    ASSERT_EQ(response.u[k], 0.3) << k;
    ASSERT_NEAR(response.y[k], 0.6, 1e-15) << k;
  }
}

// y = 2 (u + d) with a load disturbance d, under P control Kp = 0.5 reading y + n
// (n[k] = sd * Normal() of the options' seed): u = 0.5 (1 - 2 (u + d) - n) solves by hand
// to u = 0.25 (1 - 2 d - n).
TEST(SimulateClosedLoop, FeedthroughLoopReadsNoiseAndDisturbanceInTheSampleEquation) {
  const double inf = std::numeric_limits<double>::infinity();
  ClosedLoopOptions options;
  options.noise_sd = 0.01;
  options.seed = 7;
  options.load_disturbance = 0.2;  // from t = 0
  const ClosedLoopResponse response = SimulateClosedLoop(
      analysis::TransferFunction({2.0}, {1.0}), PidGains(0.5, inf, 0.0, 1.0, 10.0), options);
  analysis::Random noise(7);
  for (std::size_t k = 0; k < 50; ++k) {
    const double n = 0.01 * noise.Normal();
    const double u = 0.25 * (1.0 - 2.0 * 0.2 - n);
    ASSERT_NEAR(response.u[k], u, 1e-15) << k;
    ASSERT_NEAR(response.y[k], 2.0 * (u + 0.2), 1e-15) << k;
  }
}

TEST(SimulateClosedLoop, RefusesAFeedthroughLoopWithoutAUniqueSolution) {
  // y = -2 u and Kp = 0.5: 1 + Kp D = 0, u = 0.5 (1 - y) + I has no solution for u.
  EXPECT_THAT(
      [] {
        SimulateClosedLoop(analysis::TransferFunction({-2.0}, {1.0}),
                           PidGains(0.5, 0.1, 0.0, 1.0, 10.0), {});
      },
      ThrowsMessage<InvalidInput>(HasSubstr("1 + (Kp + bd) D = 0")));
  // 1 + Kp D = -1 with output limits: u = clamp(...) has more than one solution.
  EXPECT_THAT(
      [] {
        SimulateClosedLoop(analysis::TransferFunction({-4.0}, {1.0}),
                           PidGains(0.5, 0.1, 0.0, 1.0, 10.0, -1.0, 1.0), {});
      },
      ThrowsMessage<InvalidInput>(HasSubstr("output limits need it > 0")));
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

// The dead-zone plant of the drive: 2/(0.5 s + 1) e^(-0.0205 s) (fractional deadtime)
// behind v = dz(u - 0.3) with the dead zone [-0.2, 0.3] (compensator band w = 0.05).
const analysis::TransferFunction kDrive({2.0}, {0.5, 1.0}, 0.0205);
const analysis::InputMap kDriveMap{0.3, analysis::DeadZone{-0.2, 0.3}};

// With the compensator the plant sees v = c wherever |c| > w, so the loop is the linear
// loop there. Checked twice, independently of the loop's own code: the recorded applied u
// mapped by the InputMap and fed open loop to the linear plant reproduces y; and where
// |c| > w on every sample (this PI loop's c stays between 0.5 and 1.2) the response is the
// linear loop's without map or compensator. Tolerance 1e-12: the inverse is exact but for
// the rounding of u0 + c + upper and its subtraction again.
TEST(SimulateClosedLoop, CompensatedDeadZoneLoopIsTheLinearLoop) {
  ClosedLoopOptions options;
  options.horizon_s = 1.0;
  options.plant_input = kDriveMap;
  options.compensator = CompensatorFor(kDriveMap);
  const PidGains pi(1.0, 0.4, 0.0, 1.0, 10.0);
  const ClosedLoopResponse dz = SimulateClosedLoop(kDrive, pi, options);
  std::vector<double> v(dz.u.size());
  for (std::size_t k = 0; k < v.size(); ++k) v[k] = kDriveMap(dz.u[k]);
  const std::vector<double> y = analysis::Simulate(analysis::SampledPlant(kDrive, options.Ts), v);
  const double w = options.compensator->w;
  std::size_t outside = 0;
  for (std::size_t k = 0; k < y.size(); ++k) {
    ASSERT_NEAR(dz.y[k], y[k], 1e-12) << k;
    if (std::abs(dz.c[k]) > w) {
      ++outside;
      ASSERT_NEAR(v[k], dz.c[k], 1e-12) << k;
    }
  }
  ASSERT_EQ(outside, y.size());  // the whole run lies outside the band
  ClosedLoopOptions linear_options;
  linear_options.horizon_s = 1.0;
  const ClosedLoopResponse linear = SimulateClosedLoop(kDrive, pi, linear_options);
  for (std::size_t k = 0; k < y.size(); ++k) ASSERT_NEAR(dz.y[k], linear.y[k], 1e-12) << k;
  EXPECT_NEAR(dz.ise, linear.ise, 1e-12);
  EXPECT_GT(dz.u.front(), 0.3 + 0.3);  // the applied u does jump over the dead zone
}

// A P controller (Kp = 3, b = 1) on K/(tau s + 1), K = 2, behind v = dz(u - u0) with
// u0 = 0.3, upper = 0.3: in steady state y = K (u - u0 - upper), u = Kp (1 - y), so
//   e = 1 - y = (1 + K (u0 + upper)) / (1 + K Kp) = 2.2/7
// without a compensator, and the linear loop's e = 1/(1 + K Kp) = 1/7 with it. Tolerance:
// after 10 s the error has settled (closed-loop time constant about 0.07 s) to far below
// 1e-9.
TEST(SimulateClosedLoop, UncompensatedDeadZoneLeavesTheClosedFormSteadyStateError) {
  const analysis::TransferFunction plant({2.0}, {0.5, 1.0});
  const PidGains p(3.0, HUGE_VAL, 0.0, 1.0, 10.0);
  ClosedLoopOptions options;
  options.horizon_s = 10.0;
  options.plant_input = kDriveMap;
  EXPECT_NEAR(SimulateClosedLoop(plant, p, options).e.back(), 2.2 / 7.0, 1e-9);
  options.compensator = CompensatorFor(kDriveMap);
  EXPECT_NEAR(SimulateClosedLoop(plant, p, options).e.back(), 1.0 / 7.0, 1e-9);
}

// The limits clamp the applied u, after the compensator: u never leaves [umin, umax], and
// where the clamp does not bind u is the compensated c.
TEST(SimulateClosedLoop, LimitsClampTheAppliedInputAfterTheCompensator) {
  ClosedLoopOptions options;
  options.horizon_s = 1.0;
  options.plant_input = kDriveMap;
  options.compensator = CompensatorFor(kDriveMap);
  const PidGains limited(5.0, 0.2, 0.0, 1.0, 10.0, -1.0, 1.5);
  const ClosedLoopResponse r = SimulateClosedLoop(kDrive, limited, options);
  std::size_t clamped = 0;
  for (std::size_t k = 0; k < r.u.size(); ++k) {
    const double compensated = Compensate(*options.compensator, r.c[k]);
    ASSERT_LE(r.u[k], 1.5);
    ASSERT_GE(r.u[k], -1.0);
    if (compensated > 1.5) {
      ++clamped;
      ASSERT_EQ(r.u[k], 1.5) << k;
    } else if (compensated >= -1.0) {
      ASSERT_EQ(r.u[k], compensated) << k;
    }
  }
  EXPECT_GT(clamped, 0u);
  EXPECT_EQ(r.u.front(), 1.5);  // c = 5 would apply 5.6
}

TEST(SimulateClosedLoop, RefusesABiproperPlantWithoutDeadtimeBehindADeadZone) {
  ClosedLoopOptions options;
  options.plant_input = kDriveMap;
  EXPECT_THAT(
      [&] {
        SimulateClosedLoop(analysis::TransferFunction({0.5, 1.0}, {1.0, 2.0}),
                           PidGains(1.0, 0.1, 0.0, 1.0, 10.0), options);
      },
      ThrowsMessage<InvalidInput>(HasSubstr("ClosedLoopOptions::plant_input is set")));
  options.plant_input = analysis::InputMap{0.0, analysis::DeadZone{1.0, 0.0}};
  EXPECT_THAT(
      [&] { SimulateClosedLoop(kDrive, PidGains(1.0, 0.1, 0.0, 1.0, 10.0), options); },
      ThrowsMessage<InvalidInput>(HasSubstr("ClosedLoopOptions::plant_input: dead zone lower")));
}

}  // namespace
}  // namespace identune::design
