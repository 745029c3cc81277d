// The tuner against optima computed independently: tests/reference/tuning_optima.py
// (numpy/scipy: its own exact ZOH discretisation, the closed loop as transfer functions
// in z^-1 run by lfilter, Nyquist and the peaks on a dense refined grid, 60 SLSQP starts
// from Sobol points plus differential evolution; its output, with every start's result, is
// tests/reference/tuning_optima.json). Each optimum J* is quoted to 10 digits; the script's
// own numerical floor is about 2e-10 relative.
//
// For each problem: (1) this library's objective at the reference optimum x* equals J*
// to 1e-7 relative (the same loop, simulated another way); (2) the GA's answer is within
// 1 % of J*, and not below J* by more than the search tolerance 1e-4 (a lower value would
// mean a constraint the reference respects is not enforced); (3) every constraint of the
// answer holds by a check that shares no code with the screen or AnalyzeLoop: |S|, |T| and
// |C S| on a 40000-point log grid from C(jw) and G(jw) evaluated directly (a lower bound of
// each supremum, so it must be <= the limit), and closed-loop stability by a long
// simulation whose load response decays.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "identune/design/closed_loop.h"
#include "identune/design/pid_tuner.h"
#include "identune/design/tuning_objective.h"

namespace identune::design {
namespace {

using analysis::TransferFunction;

struct Problem {
  std::string name;
  TransferFunction plant;
  TuningOptions options;
  PidGains reference;  // x* of tuning_optima.json
  double J;            // J* of tuning_optima.json
};

struct Peaks {
  double Ms = 0.0, Mt = 0.0, Mks = 0.0;
};

Peaks DenseGridPeaks(const TransferFunction& plant, const PidGains& gains) {
  const TransferFunction C = gains.Feedback();
  Peaks p;
  constexpr int kPoints = 40000;
  for (int i = 0; i < kPoints; ++i) {
    const double w = std::pow(10.0, -4.0 + 9.0 * i / (kPoints - 1.0));  // 1e-4 .. 1e5 rad/s
    const std::complex<double> c = C.Evaluate({0.0, w});
    const std::complex<double> L = c * plant.Evaluate({0.0, w});
    const double den = std::abs(1.0 + L);
    p.Ms = std::max(p.Ms, 1.0 / den);
    p.Mt = std::max(p.Mt, std::abs(L) / den);
    p.Mks = std::max(p.Mks, std::abs(c) / den);
  }
  return p;
}

TuningOptions Options(TuningObjective objective, double Ts, double horizon_s) {
  TuningOptions o;
  o.objective = objective;
  o.closed_loop.Ts = Ts;
  o.closed_loop.horizon_s = horizon_s;
  return o;
}

std::vector<Problem> Problems() {
  std::vector<Problem> problems;
  {  // A: e^(-s)/(4 s + 1), second-order filter, Ms 1.5, Mt 1.2, Mks 10, load IAE over 25 s
    TuningOptions o = Options(TuningObjective::kLoadIae, 0.01, 25.0);
    o.ms_limit = 1.5;
    o.mt_limit = 1.2;
    o.mks_limit = 10.0;
    o.filter_order = 2;
    o.kp_max = 10.0;
    o.ti_max = 10.0;
    o.td_max = 5.0;
    o.tf_max = 2.0;
    problems.push_back(
        {"A", TransferFunction({1.0}, {4.0, 1.0}, 1.0), o,
         PidGains(2.1905361355802975, 2.4491359587461754, 0.40479225444137706, 1.0, 10.0)
             .WithFilter({2, 0.07467338285544635}),
         1.2569777048108983});
  }
  {  // B: 10/((s - 1)(s + 10)), Ms = Mt = 1.4, load IE. Without a deadtime the cost falls
     // as Kp grows (the reference widened the bound three times; it stays active), so the
     // problem is posed with its Kp bound of 20.
    TuningOptions o = Options(TuningObjective::kLoadIe, 0.001, 2.0);
    o.mt_limit = 1.4;
    o.kp_max = 20.0;
    o.ti_max = 20.0;
    o.td_max = 2.0;
    problems.push_back(
        {"B", TransferFunction({10.0}, {1.0, 9.0, -10.0}), o,
         PidGains(19.999999999999996, 0.07265360644199037, 0.21426838752156266, 1.0, 10.0),
         0.003632680322099519});
  }
  // C: the paper's plant (Eq. 19) under each objective, Ms 1.4, Eq. 15's bounds.
  const TransferFunction paper({1778}, {1, 81.15, 1813}, 0.0188);
  const auto c = [&](const char* name, TuningObjective objective, PidGains x, double J) {
    problems.push_back({name, paper, Options(objective, 0.001, 2.0), x, J});
  };
  c("C1 setpoint-ise", TuningObjective::kSetpointIse,
    PidGains(0.8583858831597846, 0.041729772036297116, 0.013732180906788282, 1.0, 10.0),
    0.045763616862487776);
  c("C2 setpoint-iae", TuningObjective::kSetpointIae,
    PidGains(0.8591693480040495, 0.04911839644213342, 0.011753218316850987, 1.0, 10.0),
    0.058500776853959637);
  c("C3 load-iae", TuningObjective::kLoadIae,
    PidGains(0.845641724048098, 0.03439482196540615, 0.01521366278265958, 1.0, 10.0),
    0.04837568695294973);
  c("C4 load-ise", TuningObjective::kLoadIse,
    PidGains(0.8152708837623762, 0.028217824289717138, 0.018197831107085453, 1.0, 10.0),
    0.017088917082818362);
  c("C5 load-ie", TuningObjective::kLoadIe,
    PidGains(0.7508252747461188, 0.02532962753208295, 0.021509928322433293, 1.0, 10.0),
    0.033735715064530575);
  {  // C6: C1 with N tuned (in (2, 100)) under Ms 1.4 and Mks 6: C1's optimum
     // has Mks 9.44 (Kp (1 + N) as w -> inf), so N and Kp trade (both limits active).
    TuningOptions o = Options(TuningObjective::kSetpointIse, 0.001, 2.0);
    o.tune_N = true;
    o.mks_limit = 6.0;
    problems.push_back({"C6 setpoint-ise, N tuned", paper, o,
                        PidGains(0.8209278904325121, 0.0409151813493217, 0.013350435509117053, 1.0,
                                 6.308806031171574),
                        0.04644996296485448});
  }
  return problems;
}

class TuningOptimum : public ::testing::TestWithParam<int> {};

TEST_P(TuningOptimum, GaIsWithinOnePercentOfTheIndependentOptimum) {
  const Problem p = Problems()[static_cast<std::size_t>(GetParam())];
  SCOPED_TRACE(p.name);
  const TuningOptions& o = p.options;
  // (1) the same objective, computed here, at the reference's optimum.
  const ObjectiveValues at_reference = EvaluateObjectives(p.plant, p.reference, o.closed_loop);
  EXPECT_NEAR(at_reference.Of(o.objective), p.J, 1e-7 * p.J);

  // (2) the GA, from its defaults (Table 2 settings).
  const TransferFunction models[] = {p.plant};
  const TuningResult r = TunePid(models, o);
  ASSERT_TRUE(r.IsSolutionUsable()) << r.message;
  EXPECT_LE(r.objective, 1.01 * p.J);
  EXPECT_GE(r.objective, (1.0 - 1e-4) * p.J);
  EXPECT_EQ(r.objective, EvaluateObjectives(p.plant, *r.gains, o.closed_loop).Of(o.objective));

  // (3) the constraints, independently.
  const Peaks peaks = DenseGridPeaks(p.plant, *r.gains);
  EXPECT_LE(peaks.Ms, o.ms_limit);
  if (o.mt_limit) EXPECT_LE(peaks.Mt, *o.mt_limit);
  if (o.mks_limit) EXPECT_LE(peaks.Mks, *o.mks_limit);
  // The exact peaks the tuner reports lie at or just above the grid's (it samples them).
  EXPECT_GE(r.Ms, peaks.Ms);
  EXPECT_LE(r.Ms, peaks.Ms * (1.0 + 1e-4));
  ClosedLoopOptions long_run = o.closed_loop;
  long_run.horizon_s = 20.0 * o.closed_loop.horizon_s;
  const ClosedLoopResponse load = SimulateClosedLoop(p.plant, *r.gains, LoadLoop(long_run));
  double tail = 0.0;
  for (std::size_t k = load.y.size() * 9 / 10; k < load.y.size(); ++k) {
    tail = std::max(tail, std::abs(load.y[k]));
  }
  double peak = 0.0;
  for (const double y : load.y) peak = std::max(peak, std::abs(y));
  EXPECT_LT(tail, 1e-6 * peak) << "the load response does not decay: not stable";
}

INSTANTIATE_TEST_SUITE_P(Reference, TuningOptimum, ::testing::Range(0, 8));

// IE's optimum lies where two peaks of |S| meet (30 and 80 rad/s), a thin wedge that the
// GA alone reaches within 1 to 15 % depending on its seed; the polish must carry every seed
// there, not only the default one.
TEST(TuningOptimum, LoadIeReachesTheOptimumFromEverySeed) {
  const Problem p = Problems()[6];
  const TransferFunction models[] = {p.plant};
  for (const std::uint64_t seed : {2, 3, 4, 5, 6}) {
    TuningOptions o = p.options;
    o.ga.seed = seed;
    const TuningResult r = TunePid(models, o);
    ASSERT_TRUE(r.IsSolutionUsable()) << r.message;
    EXPECT_LE(r.objective, 1.01 * p.J) << "seed " << seed;
    EXPECT_GE(r.objective, (1.0 - 1e-4) * p.J) << "seed " << seed;
  }
}

}  // namespace
}  // namespace identune::design
