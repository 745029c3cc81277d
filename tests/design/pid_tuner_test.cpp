#include "identune/design/pid_tuner.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "identune/analysis/error.h"
#include "identune/analysis/loop_analysis.h"
#include "identune/design/closed_loop.h"
#include "identune/design/input_compensator.h"
#include "identune/design/loop_screen.h"
#include "identune/design/tracking_cost.h"
#include "identune/design/tuning_rules.h"

namespace identune::design {
namespace {

using analysis::TransferFunction;

const TransferFunction kPaperPlant({1778}, {1, 81.15, 1813}, 0.0188);  // Eq. 19

TuningOptions ShortHorizon() {
  TuningOptions options;
  options.closed_loop.horizon_s = 0.5;
  return options;
}

// An exhaustive search, independent of the GA: a 14^4 grid over the same open box, the
// feasibility of every point by the screen (checked against the full analysis in
// loop_screen_test), and a fine compass refinement of the 8 best grid points.
double ExhaustiveBestIse(const TransferFunction& plant, const TuningOptions& options) {
  const TuningBounds b = ResolveBounds(plant, options);
  const LoopScreen screen(plant, options.ms_loop, {b.kp_max, b.ti_max, b.td_max}, options.N,
                          options.closed_loop.Ts);
  const TrackingCost cost(plant, options.closed_loop.Ts, options.closed_loop.horizon_s);
  const std::array<double, 4> upper = {b.kp_max, b.ti_max, b.td_max, b.b_max};
  auto f = [&](const std::array<double, 4>& x) {
    for (std::size_t i = 0; i < 4; ++i)
      if (!(x[i] > 0.0 && x[i] < upper[i])) return HUGE_VAL;
    const LoopScreen::Verdict v = screen.Check(x[0], x[1], x[2]);
    if (!v.stable || v.Ms > options.ms_limit) return HUGE_VAL;
    return cost.Ise(
        Discretize(PidGains(x[0], x[1], x[2], x[3], options.N), options.closed_loop.Ts));
  };
  constexpr int kSide = 14;
  std::vector<std::pair<double, std::array<double, 4>>> grid;
  for (int i = 0; i < kSide; ++i)
    for (int j = 0; j < kSide; ++j)
      for (int k = 0; k < kSide; ++k)
        for (int l = 0; l < kSide; ++l) {
          const std::array<double, 4> x = {
              upper[0] * (i + 0.5) / kSide, upper[1] * (j + 0.5) / kSide,
              upper[2] * (k + 0.5) / kSide, upper[3] * (l + 0.5) / kSide};
          const double c = f(x);
          if (std::isfinite(c)) grid.push_back({c, x});
        }
  std::sort(grid.begin(), grid.end());
  double best = HUGE_VAL;
  for (std::size_t s = 0; s < std::min<std::size_t>(8, grid.size()); ++s) {
    auto [fx, x] = grid[s];
    for (double step = 0.05; step > 1e-8; step /= 2) {
      for (bool improved = true; improved;) {
        improved = false;
        for (std::size_t i = 0; i < 4; ++i)
          for (const double sign : {1.0, -1.0}) {
            std::array<double, 4> t = x;
            t[i] += sign * step * upper[i];
            const double ft = f(t);
            if (ft < fx) {
              fx = ft;
              x = t;
              improved = true;
            }
          }
      }
    }
    best = std::min(best, fx);
  }
  return best;
}

TEST(TunePid, PaperPlantMeetsMsAndMatchesAnExhaustiveSearch) {
  const TuningOptions options = ShortHorizon();
  const TuningResult r = TunePid({&kPaperPlant, 1}, options);
  ASSERT_TRUE(r.IsSolutionUsable()) << r.message;
  EXPECT_EQ(r.termination, TuningTermination::kFeasibleController);
  // Checked by the full analysis, independently of the tuner's screen.
  const analysis::LoopAnalysis a =
      analysis::AnalyzeLoop(analysis::Series(r.gains->Feedback(), kPaperPlant));
  EXPECT_TRUE(a.nyquist.stable);
  EXPECT_LE(a.peaks.Ms, 1.4);
  EXPECT_DOUBLE_EQ(r.Ms, a.peaks.Ms);
  const double exhaustive = ExhaustiveBestIse(kPaperPlant, options);
  EXPECT_LE(r.objective, exhaustive * 1.01);
  EXPECT_TRUE(r.ms_active);  // the tightest constraint: the optimum sits on Ms = 1.4
}

TEST(TunePid, SameSeedIsBitIdenticalForOneAndTwoThreadsAndSeedsAgree) {
  TuningOptions options = ShortHorizon();
  options.ga.threads = 1;
  const TuningResult one = TunePid({&kPaperPlant, 1}, options);
  options.ga.threads = 2;
  const TuningResult two = TunePid({&kPaperPlant, 1}, options);
  ASSERT_TRUE(one.IsSolutionUsable() && two.IsSolutionUsable());
  EXPECT_EQ(one.gains->Kp(), two.gains->Kp());
  EXPECT_EQ(one.gains->Ti(), two.gains->Ti());
  EXPECT_EQ(one.gains->Td(), two.gains->Td());
  EXPECT_EQ(one.gains->b(), two.gains->b());
  EXPECT_EQ(one.objective, two.objective);
  EXPECT_EQ(one.ga.history, two.ga.history);
  for (const std::uint64_t seed : {2u, 3u}) {
    options.ga.seed = seed;
    const TuningResult other = TunePid({&kPaperPlant, 1}, options);
    ASSERT_TRUE(other.IsSolutionUsable());
    EXPECT_NEAR(other.objective, one.objective, 0.01 * one.objective) << "seed " << seed;
  }
}

TEST(TunePid, BeatsZieglerNicholsAndAmigoUnderTheSameMsLimit) {
  // A baseline either violates Ms <= 1.4 (then it is not a competitor under the limit) or
  // has a larger ISE than the GA's controller.
  const TuningOptions options = ShortHorizon();
  const TuningResult r = TunePid({&kPaperPlant, 1}, options);
  ASSERT_TRUE(r.IsSolutionUsable());
  const RuleResult zn = ZieglerNichols(r.bounds.Ku, r.bounds.Tu_s, options.N);
  const RuleResult amigo = Amigo(ApproximateFopdt(kPaperPlant), options.N);
  for (const RuleResult* rule : {&zn, &amigo}) {
    ASSERT_TRUE(rule->gains);
    const LoopPerformance p = EvaluateController(kPaperPlant, *rule->gains, options);
    EXPECT_TRUE(p.Ms > options.ms_limit || p.ise > r.objective)
        << rule->note << ": Ms " << p.Ms << " ISE " << p.ise << " vs " << r.objective;
  }
  // Ziegler-Nichols is the aggressive classic: far outside Ms 1.4 on this plant.
  EXPECT_GT(EvaluateController(kPaperPlant, *zn.gains, options).Ms, 2.0);
}

TEST(TunePid, InfeasibleLimitIsAResultThatSaysWhatToRelax) {
  // A stable plant always admits a slow controller with Ms just above 1 (Kp -> 0), so an
  // infeasible limit needs a plant that demands gain: an unstable pole with a deadtime of
  // half its time constant, where no PID gets Ms near 1.5 (|L| > 1 is needed up to the
  // unstable pole's frequency, and the deadtime's phase lag is already large there).
  const TransferFunction unstable({1.0}, {1.0, -1.0}, 0.5);
  TuningOptions options = ShortHorizon();
  options.closed_loop.horizon_s = 5.0;
  options.closed_loop.Ts = 0.01;
  options.kp_max = 10.0;
  options.ti_max = 20.0;
  options.td_max = 2.0;
  options.ms_limit = 1.5;
  options.ga.generations = 30;
  const TuningResult r = TunePid({&unstable, 1}, options);
  EXPECT_EQ(r.termination, TuningTermination::kNoFeasibleController);
  EXPECT_FALSE(r.IsSolutionUsable());
  EXPECT_FALSE(r.gains);
  EXPECT_THAT(r.message, ::testing::HasSubstr("no stable controller with Ms <= 1.5"));
  EXPECT_THAT(r.message, ::testing::HasSubstr("relax TuningOptions::ms_limit or widen the bounds"));
  ASSERT_TRUE(r.lowest_stable_ms);  // some candidates stabilise it, none robustly enough
  EXPECT_GT(*r.lowest_stable_ms, 1.5);
  // The message's Ms is the limit that would have been feasible: it is.
  options.ms_limit = *r.lowest_stable_ms * 1.05;
  EXPECT_TRUE(TunePid({&unstable, 1}, options).IsSolutionUsable());
}

TEST(TunePid, RobustTuningHoldsTheLimitForEveryModel) {
  // The paper's plant and two perturbations (gain +20 %, deadtime +30 %): one controller,
  // Ms <= 1.4 on each, the objective the worst of the three ISEs.
  const std::vector<TransferFunction> models = {
      kPaperPlant, TransferFunction({1.2 * 1778}, {1, 81.15, 1813}, 0.0188),
      TransferFunction({1778}, {1, 81.15, 1813}, 1.3 * 0.0188)};
  TuningOptions options = ShortHorizon();
  options.ga.generations = 80;
  const TuningResult r = TunePid(models, options);
  ASSERT_TRUE(r.IsSolutionUsable());
  ASSERT_EQ(r.per_model.size(), 3u);
  double worst = 0.0;
  for (std::size_t m = 0; m < 3; ++m) {
    const analysis::LoopAnalysis a =
        analysis::AnalyzeLoop(analysis::Series(r.gains->Feedback(), models[m]));
    EXPECT_TRUE(a.nyquist.stable);
    EXPECT_LE(a.peaks.Ms, 1.4) << "model " << m;
    worst = std::max(worst, r.per_model[m].ise);
  }
  EXPECT_DOUBLE_EQ(r.objective, worst);
  // The nominal-only design is more aggressive: on the slower-delay model it breaks 1.4.
  const TuningResult nominal = TunePid({&kPaperPlant, 1}, options);
  EXPECT_GT(EvaluateController(models[2], *nominal.gains, options).Ms, 1.4);
}

TEST(TunePid, SampledLoopMsIsTheConstraintWhenAsked) {
  TuningOptions options = ShortHorizon();
  options.ms_loop = LoopScreen::Loop::kSampled;
  options.closed_loop.Ts = 0.002;
  options.ga.generations = 60;
  const TuningResult r = TunePid({&kPaperPlant, 1}, options);
  ASSERT_TRUE(r.IsSolutionUsable());
  const analysis::LoopAnalysis a = analysis::AnalyzeSampledLoop(
      analysis::SampledPlant(kPaperPlant, 0.002), DiscreteFeedback(Discretize(*r.gains, 0.002)));
  EXPECT_TRUE(a.nyquist.stable);
  EXPECT_LE(a.peaks.Ms, 1.4);
  EXPECT_DOUBLE_EQ(r.Ms, a.peaks.Ms);
}

// Eq. 15's defaults Kp < Ku, Ti < Tu, Td < Tu for the paper's Eq. 19 plant
// G(s) = 1778/(s^2 + 81.15 s + 1813) e^(-0.0188 s). Independent reference (scipy brentq on
// arg G(jw) = -atan2(81.15 w, 1813 - w^2) - 0.0188 w = -pi, then Ku = 1/|G(jw)|,
// Tu = 2 pi/w): w180 = 62.627951777 rad/s, Ku = 3.0948114256, Tu = 0.1003255755 s.
// Tolerance 1e-7 relative: the crossover search is converged far below that.
TEST(ResolveBounds, DefaultsToEquation15WithThePaperPlantsUltimateGainAndPeriod) {
  const TuningBounds b = ResolveBounds(kPaperPlant, TuningOptions{});
  EXPECT_NEAR(b.kp_max, 3.0948114256, 3.0948114256 * 1e-7);
  EXPECT_NEAR(b.ti_max, 0.1003255755, 0.1003255755 * 1e-7);
  EXPECT_NEAR(b.td_max, 0.1003255755, 0.1003255755 * 1e-7);
  EXPECT_DOUBLE_EQ(b.b_max, 1.0);
  ASSERT_TRUE(b.Ku && b.Tu_s);
  EXPECT_NEAR(*b.Ku, 3.0948114256, 3.0948114256 * 1e-7);
  EXPECT_NEAR(*b.Tu_s, 0.1003255755, 0.1003255755 * 1e-7);
  TuningOptions given;
  given.kp_max = 2.0;
  given.td_max = 0.05;
  const TuningBounds g = ResolveBounds(kPaperPlant, given);
  EXPECT_EQ(g.kp_max, 2.0);
  EXPECT_NEAR(g.ti_max, 0.1003255755, 0.1003255755 * 1e-7);
  EXPECT_EQ(g.td_max, 0.05);
}

TEST(ResolveBounds, ExplainsAMissingCrossoverNamingTheOptionField) {
  // Unstable and without phase crossover: neither Eq. 15 nor the time-scale rule applies.
  EXPECT_THAT(
      [] {
        ResolveBounds(TransferFunction({1.0}, {1.0, -1.0}), TuningOptions{});
      },
      ::testing::ThrowsMessage<InvalidInput>(::testing::HasSubstr("give TuningOptions::kp_max")));
  TuningOptions bad;
  bad.ms_limit = 0.5;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("TuningOptions::ms_limit 0.5 is not above 1"));
  TuningOptions noisy;
  noisy.closed_loop.noise_sd = 0.1;
  EXPECT_FALSE(noisy.IsValid(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("noise-free"));
  TuningOptions short_horizon;
  short_horizon.closed_loop.horizon_s = 0.005;  // 5 samples of Ts 1 ms
  EXPECT_FALSE(short_horizon.IsValid(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("shorter than 10 samples"));
}

// The tuned loop checked by the full continuous analysis (analysis/loop_analysis.h),
// independently of the tuner's screen and its own confirmation.
void ExpectStableWithinTheLimit(const TransferFunction& plant, const TuningResult& r,
                                double ms_limit) {
  ASSERT_TRUE(r.IsSolutionUsable()) << r.message;
  const analysis::LoopAnalysis a =
      analysis::AnalyzeLoop(analysis::Series(r.gains->Feedback(), plant));
  EXPECT_TRUE(a.nyquist.stable);
  EXPECT_LE(a.peaks.Ms, ms_limit);
}

// K e^(-theta s)/(s (tau s + 1)) with K = 1, tau = 0.1 s, theta = 0.02 s: the existing
// machinery (Eq. 15: the delay gives a phase crossover) tunes it, and integral action
// removes the error of the step within the horizon.
TEST(TunePid, IntegratingPlantTunesWithEquation15Bounds) {
  const TransferFunction plant({1.0}, {0.1, 1.0, 0.0}, 0.02);
  const TuningOptions options;
  const TuningResult r = TunePid({&plant, 1}, options);
  ExpectStableWithinTheLimit(plant, r, options.ms_limit);
  EXPECT_TRUE(r.bounds.Ku.has_value());
  EXPECT_TRUE(r.bounds.explanation.empty());
  EXPECT_TRUE(r.note.empty());
  const ClosedLoopResponse step = SimulateClosedLoop(plant, *r.gains, options.closed_loop);
  EXPECT_LT(std::abs(step.e.back()), 0.02);
}

// 2/(s + 1), no deadtime: no phase crossover. The time-scale rule of ResolveBounds with
// K = 2, tau = 1 s, theta = 0, Ts = 1 ms: theta_e = 0.5 ms, kp_max = 5 tau/(K 2 theta_e) =
// 2500, ti_max = 2 (tau + theta_e) = 2.001 s, td_max = tau + theta_e = 1.0005 s.
TEST(ResolveBounds, FirstOrderPlantWithoutDeadtimeGetsBoundsFromItsTimeScales) {
  const TransferFunction plant({2.0}, {1.0, 1.0});
  const TuningBounds b = ResolveBounds(plant, TuningOptions{});
  EXPECT_FALSE(b.Ku.has_value());
  EXPECT_NEAR(b.kp_max, 2500.0, 1e-9);
  EXPECT_NEAR(b.ti_max, 2.001, 1e-12);
  EXPECT_NEAR(b.td_max, 1.0005, 1e-12);
  EXPECT_THAT(b.explanation, ::testing::HasSubstr("no phase crossover"));
  EXPECT_THAT(b.explanation, ::testing::HasSubstr("kp_max, ti_max, td_max"));
  // A bound that is given is kept, and the explanation names only the defaulted ones.
  TuningOptions given;
  given.kp_max = 10.0;
  const TuningBounds g = ResolveBounds(plant, given);
  EXPECT_EQ(g.kp_max, 10.0);
  EXPECT_NEAR(g.ti_max, 2.001, 1e-12);
  EXPECT_THAT(g.explanation, ::testing::HasSubstr("default ti_max, td_max from"));
  // 1/(s (0.1 s + 1)), no deadtime: the lag counted as deadtime, theta_e = 0.1 + 0.0005 s;
  // kp_max = 5/(2 theta_e) = 24.8756..., ti_max = 16 theta_e, td_max = 2 theta_e.
  const TuningBounds i = ResolveBounds(TransferFunction({1.0}, {0.1, 1.0, 0.0}), TuningOptions{});
  EXPECT_NEAR(i.kp_max, 5.0 / 0.201, 1e-9);
  EXPECT_NEAR(i.ti_max, 16.0 * 0.1005, 1e-12);
  EXPECT_NEAR(i.td_max, 0.201, 1e-12);
  EXPECT_THAT(i.explanation, ::testing::HasSubstr("integrating"));
}

TEST(TunePid, FirstOrderPlantWithoutDeadtimeTunesWithDefaultBounds) {
  const TransferFunction plant({2.0}, {1.0, 1.0});
  const TuningOptions options = ShortHorizon();
  const TuningResult r = TunePid({&plant, 1}, options);
  ExpectStableWithinTheLimit(plant, r, options.ms_limit);
  EXPECT_FALSE(r.bounds.explanation.empty());
}

// 2 (1 + 0.5 s)/((1 + s)(1 + 0.2 s)): the zero keeps the phase above -180 deg without
// deadtime (time-scale bounds); with e^(-0.02 s) the phase does cross -180 deg, so Eq. 15
// applies. Independent reference (bisection in Python on atan(0.5 w) - atan(w) -
// atan(0.2 w) - 0.02 w = -pi): w180 = 81.005105 rad/s, Ku = 16.2281453. Both tune to a
// stable loop within the Ms limit.
TEST(TunePid, PlantWithAZeroTunesWithAndWithoutPhaseCrossover) {
  const TuningOptions options = ShortHorizon();
  const TransferFunction no_delay({1.0, 2.0}, {0.2, 1.2, 1.0});
  const TuningResult free = TunePid({&no_delay, 1}, options);
  ExpectStableWithinTheLimit(no_delay, free, options.ms_limit);
  EXPECT_FALSE(free.bounds.Ku.has_value());
  EXPECT_THAT(free.bounds.explanation, ::testing::HasSubstr("two-point"));
  const TransferFunction delayed({1.0, 2.0}, {0.2, 1.2, 1.0}, 0.02);
  const TuningResult eq15 = TunePid({&delayed, 1}, options);
  ExpectStableWithinTheLimit(delayed, eq15, options.ms_limit);
  ASSERT_TRUE(eq15.bounds.Ku.has_value());
  EXPECT_NEAR(*eq15.bounds.Ku, 16.2281453, 1e-6);
  EXPECT_TRUE(eq15.bounds.explanation.empty());
}

// 2/(0.5 s + 1) e^(-0.05 s) behind v = dz(u - 0.3), dead zone [-0.2, 0.3]: tuned with the
// compensator the loop's ISE is lower than the best the GA finds without it (the dead zone
// delays and distorts every response from rest), the bounds are the linear part's, and the
// result says that Ms is of the linear part.
TEST(TunePid, DeadZonePlantTunesAndTheCompensatorLowersTheIse) {
  const TransferFunction plant({2.0}, {0.5, 1.0}, 0.05);
  const analysis::InputMap map{0.3, analysis::DeadZone{-0.2, 0.3}};
  TuningOptions options;
  options.closed_loop.horizon_s = 1.0;
  options.closed_loop.plant_input = map;
  TuningOptions compensated = options;
  compensated.closed_loop.compensator = CompensatorFor(map);
  const TuningResult with = TunePid({&plant, 1}, compensated);
  const TuningResult without = TunePid({&plant, 1}, options);
  ExpectStableWithinTheLimit(plant, with, options.ms_limit);
  ExpectStableWithinTheLimit(plant, without, options.ms_limit);
  EXPECT_LT(with.objective, without.objective);
  EXPECT_EQ(with.note, kLinearPartNote);
  EXPECT_THAT(without.note, ::testing::HasSubstr("uncompensated"));
  const TuningBounds linear = ResolveBounds(plant, TuningOptions{});
  EXPECT_EQ(with.bounds.kp_max, linear.kp_max);
  // The objective is the loop with the dead zone: SimulateClosedLoop's ISE of it.
  EXPECT_EQ(with.objective,
            SimulateClosedLoop(plant, *with.gains, compensated.closed_loop).ise);
}

}  // namespace
}  // namespace identune::design

namespace identune::design {
namespace tuner_extensions_test {

const analysis::TransferFunction kPaper({1778}, {1, 81.15, 1813}, 0.0188);  // Eq. 19

// The defaults (Table 2's GA, Ms 1.4, N 10, the set-point ISE) reproduce the paper's
// tuning as it was before any option beyond the paper existed, bit for bit: the values
// below are what the tuner gave then (identune tune on datasets/paper-servo/model.json, the
// same at 2c7cc0e, before the screen's early end and the tuned N). The screen may end a
// scan early and the cost loop may change, but never the GA's path: this pins it.
TEST(TunePid, TheDefaultsReproduceThePapersTuningBitForBit) {
  const analysis::TransferFunction models[] = {kPaper};
  const TuningResult r = TunePid(models, TuningOptions{});
  ASSERT_TRUE(r.IsSolutionUsable()) << r.message;
  EXPECT_EQ(r.gains->Kp(), 0.8567785748952969);
  EXPECT_EQ(r.gains->Ti(), 0.040895459867232926);
  EXPECT_EQ(r.gains->Td(), 0.01374092866909563);
  EXPECT_EQ(r.gains->b(), 0.9999998807907104);
  EXPECT_EQ(r.gains->N(), 10.0);
  EXPECT_EQ(r.objective, 0.045772523856652605);
  EXPECT_EQ(r.ga.evaluations, 13568u);
}

TEST(TuningOptions, RefusesInvalidFiltersAndLimitsNamingTheField) {
  const auto why = [](const TuningOptions& o) {
    std::string reason;
    EXPECT_FALSE(o.IsValid(&reason));
    return reason;
  };
  TuningOptions o;
  o.mt_limit = 0.9;
  EXPECT_THAT(why(o), ::testing::HasSubstr("TuningOptions::mt_limit 0.9 is below 1"));
  o = {};
  o.mks_limit = 0.0;
  EXPECT_THAT(why(o), ::testing::HasSubstr("TuningOptions::mks_limit 0 is not positive"));
  o = {};
  o.filter_order = 3;
  EXPECT_THAT(why(o), ::testing::HasSubstr("TuningOptions::filter_order 3 is not 0, 1 or 2"));
  o = {};
  o.filter_order = 2;
  o.Tf = -1.0;
  EXPECT_THAT(why(o), ::testing::HasSubstr("TuningOptions::Tf -1 is not positive"));
  o = {};
  o.filter_order = 2;
  o.tune_N = true;
  EXPECT_THAT(why(o),
              ::testing::HasSubstr("TuningOptions::tune_N needs TuningOptions::filter_order 0"));
  o = {};
  o.filter_order = 2;
  o.tf_max = 0.0005;  // below Ts = 1 ms: the tuned range is empty
  EXPECT_THAT(
      [&] { ResolveBounds(kPaper, o); },
      ::testing::ThrowsMessage<InvalidInput>(::testing::HasSubstr("TuningOptions::tf_max")));
}

// Unconstrained, the second-order filter is best as fast as allowed (it only adds lag):
// Tf ends on its lower bound Ts, reported in seconds, and the ISE beats the N = 10
// derivative filter's; with Mks <= 5 (the N = 10 tuning has Mks = Kp (1 + N) = 9.4) the
// filter slows until Mks is active, at a cost in ISE.
TEST(TunePid, TunesTheMeasurementFilterAgainstTheNoiseLimit) {
  const analysis::TransferFunction models[] = {kPaper};
  TuningOptions paper;
  const TuningResult reference = TunePid(models, paper);
  ASSERT_TRUE(reference.IsSolutionUsable());
  ASSERT_TRUE(reference.Mks.has_value());
  EXPECT_NEAR(*reference.Mks, reference.gains->Kp() * 11.0, 1e-9 * *reference.Mks);

  TuningOptions free = paper;
  free.filter_order = 2;
  const TuningResult fast = TunePid(models, free);
  ASSERT_TRUE(fast.IsSolutionUsable()) << fast.message;
  EXPECT_EQ(fast.gains->filter().order, 2);
  EXPECT_LT(fast.gains->filter().Tf, 1.05e-3);
  EXPECT_LT(fast.objective, reference.objective);
  bool tf_at_lower = false;
  for (const ActiveBound& b : fast.active_bounds) {
    if (b.parameter == "Tf" && !b.upper) tf_at_lower = std::abs(b.bound - 1e-3) < 1e-15;
  }
  EXPECT_TRUE(tf_at_lower);

  TuningOptions quiet = free;
  quiet.mks_limit = 5.0;
  quiet.mt_limit = 1.3;
  const TuningResult limited = TunePid(models, quiet);
  ASSERT_TRUE(limited.IsSolutionUsable()) << limited.message;
  ASSERT_TRUE(limited.Mks.has_value());
  EXPECT_LE(*limited.Mks, 5.0);
  EXPECT_TRUE(limited.mks_active);
  EXPECT_LE(limited.Mt, 1.3);
  EXPECT_GT(limited.gains->filter().Tf, fast.gains->filter().Tf);
  EXPECT_GT(limited.objective, fast.objective);
  // The result is what EvaluateController says of its gains.
  const LoopPerformance p = EvaluateController(kPaper, *limited.gains, quiet);
  EXPECT_EQ(p.Mks, limited.Mks);
  EXPECT_EQ(p.ise, limited.objective);
}

// N tuned in (kTunedNMin, kTunedNMax): unconstrained, its optimum can only improve on
// N = 10's, a point of its box; the fastest derivative filter wins, N on its upper bound,
// reported as "N". Under Mks <= 6 (the N = 10 tuning has Mks = Kp (1 + N) = 9.4) N falls
// until Mks is active.
TEST(TunePid, TunesNAgainstTheNoiseLimit) {
  const analysis::TransferFunction models[] = {kPaper};
  const TuningOptions paper;
  const TuningResult reference = TunePid(models, paper);
  ASSERT_TRUE(reference.IsSolutionUsable());

  TuningOptions free = paper;
  free.tune_N = true;
  const TuningBounds bounds = ResolveBounds(kPaper, free);
  EXPECT_EQ(bounds.n_min, 2.0);
  EXPECT_EQ(bounds.n_max, 100.0);
  EXPECT_EQ(bounds.tf_max, 0.0);  // no measurement filter is tuned
  const TuningResult fast = TunePid(models, free);
  ASSERT_TRUE(fast.IsSolutionUsable()) << fast.message;
  EXPECT_LT(fast.objective, reference.objective);
  EXPECT_GT(fast.gains->N(), 90.0);
  bool at_upper = false;
  for (const ActiveBound& b : fast.active_bounds) {
    if (b.parameter == "N" && b.upper) at_upper = std::abs(b.bound - 100.0) < 1e-12;
  }
  EXPECT_TRUE(at_upper);
  ASSERT_TRUE(fast.Mks.has_value());
  EXPECT_NEAR(*fast.Mks, fast.gains->Kp() * (1.0 + fast.gains->N()), 1e-9 * *fast.Mks);

  TuningOptions quiet = free;
  quiet.mks_limit = 6.0;
  const TuningResult limited = TunePid(models, quiet);
  ASSERT_TRUE(limited.IsSolutionUsable()) << limited.message;
  EXPECT_LE(*limited.Mks, 6.0);
  EXPECT_TRUE(limited.mks_active);
  EXPECT_LT(limited.gains->N(), 10.0);
  EXPECT_GT(limited.objective, fast.objective);
  const LoopPerformance p = EvaluateController(kPaper, *limited.gains, quiet);
  EXPECT_EQ(p.Mks, limited.Mks);
  EXPECT_EQ(p.ise, limited.objective);
}

// A drive sampled slowly for its derivative (the DC motor of ../shared's staircase
// recording as identune fits it, 120/(s + 3.51) e^(-0.023 s), at its Ts of 10 ms): the
// N = 10 optimum's derivative filter Td/N lies below one sample. A tuned N still holds that
// controller, so its optimum is no worse (within the GA's 1 %); a range of Td/N in
// (Ts, Td's bound), as the tuned N had first, left it out and gave an ISE about 45 % worse.
TEST(TunePid, ATunedNDoesNoWorseThanTheDefaultWhereTdOverNIsBelowASample) {
  const analysis::TransferFunction motor({120.0}, {1.0, 3.51}, 0.023);
  const analysis::TransferFunction models[] = {motor};
  TuningOptions fixed;
  fixed.closed_loop.Ts = 0.01;
  const TuningResult by_default = TunePid(models, fixed);
  ASSERT_TRUE(by_default.IsSolutionUsable()) << by_default.message;
  EXPECT_LT(by_default.gains->Td() / by_default.gains->N(), fixed.closed_loop.Ts);
  TuningOptions tuned = fixed;
  tuned.tune_N = true;
  const TuningResult r = TunePid(models, tuned);
  ASSERT_TRUE(r.IsSolutionUsable()) << r.message;
  EXPECT_LE(r.objective, 1.01 * by_default.objective);
  EXPECT_LE(r.Ms, 1.4);
}

}  // namespace tuner_extensions_test
}  // namespace identune::design
