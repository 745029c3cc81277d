#include "identune/design/pid_tuner.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "identune/analysis/error.h"
#include "identune/analysis/loop_analysis.h"
#include "identune/analysis/random.h"
#include "identune/design/input_compensator.h"
#include "identune/design/tracking_cost.h"
#include "identune/design/tuning_rules.h"

namespace identune::design {
namespace {

constexpr double kActiveFraction = 0.01;

// Everything a cost evaluation needs for one model.
struct ModelContext {
  LoopScreen screen;
  TrackingCost cost;  // of the objective's loop (set point or load)
};

analysis::LoopAnalysis ExactAnalysis(const analysis::TransferFunction& plant, const PidGains& gains,
                                     const TuningOptions& options) {
  if (options.ms_loop == LoopScreen::Loop::kSampled) {
    return analysis::AnalyzeSampledLoop(
        analysis::SampledPlant(plant, options.closed_loop.Ts),
        DiscreteFeedback(Discretize(gains, options.closed_loop.Ts)));
  }
  const analysis::TransferFunction C = gains.Feedback();
  return analysis::AnalyzeLoop(analysis::Series(C, plant), C);
}

// Direct search in coordinates scaled to the box: poll x +- step d for each direction d
// in turn, move to the first improvement; when none improves, halve the step. The
// directions are the axes, and with `constrained` also a random orthonormal basis drawn
// anew each iteration. Deterministic (a fixed seed).
//
// Without `constrained` this is a compass search, which polishes the paper's problem (so
// that its tuning is reproduced bit for bit). The other problems' optima lie on a
// constraint's surface (Ms, Mt or Mks active), where every axis may leave the feasible set
// or fail to improve while a direction along the surface improves: a linear objective like
// IE = Ti/Kp stalls a compass search there, and where two constraints meet (on the paper's
// plant under load-ie, Ms's peaks at 30 and at 80 rad/s) the feasible set near the optimum
// is a thin wedge along their edge. So `constrained` adds the random bases (mesh adaptive
// direct search, Audet and Dennis 2006: its dense directions reach every descent direction
// of the feasible cone), halves the step only after 32 bases found no better point, and
// after a success doubles it (up to its start) and polls that direction first again (a
// pattern move, as Hooke and Jeeves's), so that the search travels along the edge.
std::vector<double> DirectSearch(std::vector<double> x, double fx, const std::vector<double>& lower,
                                 const std::vector<double>& upper, bool constrained,
                                 std::size_t max_evaluations,
                                 const std::function<double(const std::vector<double>&)>& f) {
  constexpr double kStartStep = 1.0 / 64.0;
  const int bases_per_step = constrained ? 32 : 1;
  const std::size_t n = x.size();
  analysis::Random random(1);
  double step = kStartStep;
  std::vector<std::vector<double>> directions;
  std::vector<double> last;  // the direction of the last success
  int failures = 0;          // bases polled in vain at this step
  for (std::size_t evaluations = 0; step > 1e-7 && evaluations < max_evaluations;) {
    directions.clear();
    if (!last.empty()) directions.push_back(last);
    for (std::size_t i = 0; i < n; ++i) {
      directions.emplace_back(n, 0.0);
      directions.back()[i] = 1.0;
    }
    const std::size_t basis = directions.size();
    // A random orthonormal basis by Gram-Schmidt of normal draws.
    for (std::size_t k = 0; constrained && k < n; ++k) {
      std::vector<double> d(n);
      for (double& v : d) v = random.Normal();
      for (std::size_t b = basis; b < directions.size(); ++b) {
        double dot = 0.0;
        for (std::size_t i = 0; i < n; ++i) dot += d[i] * directions[b][i];
        for (std::size_t i = 0; i < n; ++i) d[i] -= dot * directions[b][i];
      }
      double norm = 0.0;
      for (const double v : d) norm += v * v;
      norm = std::sqrt(norm);
      if (!(norm > 1e-12)) continue;
      for (double& v : d) v /= norm;
      directions.push_back(std::move(d));
    }
    bool improved = false;
    for (std::size_t k = 0; k < directions.size() && !improved; ++k) {
      for (const double sign : {1.0, -1.0}) {
        std::vector<double> trial = x;
        bool inside = true;
        for (std::size_t i = 0; i < n; ++i) {
          trial[i] += sign * step * directions[k][i] * (upper[i] - lower[i]);
          inside = inside && trial[i] > lower[i] && trial[i] < upper[i];
        }
        if (!inside) continue;
        const double ft = f(trial);
        ++evaluations;
        if (ft < fx) {
          x = std::move(trial);
          fx = ft;
          improved = true;
          if (constrained) {
            last = directions[k];
            for (double& v : last) v *= sign;
          }
          break;
        }
      }
    }
    if (!improved) last.clear();
    if (improved) {
      if (constrained) step = std::min(2.0 * step, kStartStep);
      failures = 0;
    } else if (++failures == bases_per_step) {
      step /= 2.0;
      failures = 0;
    }
  }
  return x;
}

}  // namespace

bool TuningOptions::IsValid(std::string* why) const {
  auto fail = [&](std::string message) {
    if (why != nullptr) *why = std::move(message);
    return false;
  };
  if (!(ms_limit > 1.0) || !std::isfinite(ms_limit)) {
    return fail(fmt::format("TuningOptions::ms_limit {} is not above 1 (Ms >= 1 for every loop)",
                            ms_limit));
  }
  if (!(N > 0.0) || !std::isfinite(N)) {
    return fail(fmt::format("TuningOptions::N {} is not positive", N));
  }
  if (mt_limit && !(*mt_limit >= 1.0 && std::isfinite(*mt_limit))) {
    return fail(
        fmt::format("TuningOptions::mt_limit {} is below 1 (Mt >= |T(0)| = 1 with integral action)",
                    *mt_limit));
  }
  if (mks_limit && !(*mks_limit > 0.0 && std::isfinite(*mks_limit))) {
    return fail(fmt::format("TuningOptions::mks_limit {} is not positive", *mks_limit));
  }
  if (filter_order < 0 || filter_order > 2) {
    return fail(fmt::format("TuningOptions::filter_order {} is not 0, 1 or 2", filter_order));
  }
  if (tune_N && filter_order != 0) {
    return fail(
        "TuningOptions::tune_N needs TuningOptions::filter_order 0 (N does not act with a "
        "measurement filter)");
  }
  if (!(b_max > 0.0) || !std::isfinite(b_max)) {
    return fail(fmt::format("TuningOptions::b_max {} is not positive", b_max));
  }
  for (const auto& [name, value] :
       {std::pair{"kp_max", kp_max}, std::pair{"ti_max", ti_max}, std::pair{"td_max", td_max},
        std::pair{"Tf", Tf}, std::pair{"tf_max", tf_max}}) {
    if (value && !(*value > 0.0 && std::isfinite(*value))) {
      return fail(fmt::format("TuningOptions::{} {} is not positive", name, *value));
    }
  }
  if (closed_loop.noise_sd != 0.0 || closed_loop.load_disturbance != 0.0) {
    return fail(
        "TuningOptions::closed_loop has measurement noise or a load disturbance: the "
        "objective is the noise-free, undisturbed loop");
  }
  return closed_loop.IsValid(why) && ga.IsValid(why);
}

namespace {

// The defaults from the model's time scales (ResolveBounds's second rule), with the line
// that explains them; std::nullopt when neither rule applies.
struct TimeScaleBounds {
  double kp_max, ti_max, td_max;
  std::string how;
};

bool IsStable(const analysis::TransferFunction& g) {
  for (const auto& p : g.Poles()) {
    if (!(p.real() < 0.0)) return false;
  }
  return true;
}

std::optional<TimeScaleBounds> FromTimeScales(const analysis::TransferFunction& plant,
                                              double Ts) {
  constexpr double kGainFactor = 5.0;
  const double half_sample = Ts / 2.0;
  if (plant.StaticGain()) {
    if (!IsStable(plant)) return std::nullopt;
    Fopdt f;
    try {
      f = ApproximateFopdt(plant);
    } catch (const InvalidInput&) {
      return std::nullopt;
    }
    const double theta_e = f.theta + half_sample;
    const double Kc = f.tau / (std::abs(f.K) * (theta_e + theta_e));
    const double T = f.tau + theta_e;
    return TimeScaleBounds{
        kGainFactor * Kc, 2.0 * T, T,
        fmt::format("its first-order approximation ({}) K {:.4g}, tau {:.4g} s, theta {:.4g} s "
                    "with theta_e = theta + Ts/2 = {:.4g} s: kp_max = 5 tau/(|K| 2 theta_e), "
                    "ti_max = 2 (tau + theta_e), td_max = tau + theta_e",
                    f.method, f.K, f.tau, f.theta, theta_e)};
  }
  // Integrating: den(s) = s den0(s) with den0(0) != 0.
  std::vector<double> den0 = plant.den();
  den0.pop_back();
  if (den0.empty() || den0.back() == 0.0 || plant.num().size() > den0.size()) return std::nullopt;
  const analysis::TransferFunction G0(plant.num(), den0, plant.delay_s());
  if (!IsStable(G0)) return std::nullopt;
  double lag = plant.delay_s();
  if (G0.order() > 0) {
    try {
      const Fopdt f0 = ApproximateFopdt(G0);
      lag = f0.tau + f0.theta;
    } catch (const InvalidInput&) {
      return std::nullopt;
    }
  }
  const double K1 = *G0.StaticGain();
  const double theta_e = lag + half_sample;
  const double Kc = 1.0 / (std::abs(K1) * (theta_e + theta_e));
  return TimeScaleBounds{
      kGainFactor * Kc, 16.0 * theta_e, 2.0 * theta_e,
      fmt::format("its integrating approximation K' {:.4g}/s with its lags and deadtime as "
                  "theta_e = {:.4g} s (Ts/2 included): kp_max = 5/(|K'| 2 theta_e), ti_max = "
                  "16 theta_e, td_max = 2 theta_e",
                  K1, theta_e)};
}

}  // namespace

TuningBounds ResolveBounds(const analysis::TransferFunction& plant, const TuningOptions& options) {
  TuningBounds b;
  const analysis::UltimateGain u = analysis::ComputeUltimateGain(plant);
  b.Ku = u.Ku;
  b.Tu_s = u.Tu_s;
  b.b_max = options.b_max;
  const bool crossover = u.Ku && u.Tu_s;
  const bool defaulted = !options.kp_max || !options.ti_max || !options.td_max;
  std::optional<TimeScaleBounds> scales;
  if (!crossover && defaulted) {
    scales = FromTimeScales(plant, options.closed_loop.Ts);
    if (!scales) {
      throw InvalidInput(
          "the model has no phase crossover, so Ku and Tu (Eq. 15's bounds) are undefined, "
          "and it is neither stable with a finite static gain nor integrating, so it has no "
          "time-scale defaults; give TuningOptions::kp_max, TuningOptions::ti_max and "
          "TuningOptions::td_max");
    }
  }
  b.kp_max = options.kp_max ? *options.kp_max : (crossover ? *u.Ku : scales->kp_max);
  b.ti_max = options.ti_max ? *options.ti_max : (crossover ? *u.Tu_s : scales->ti_max);
  b.td_max = options.td_max ? *options.td_max : (crossover ? *u.Tu_s : scales->td_max);
  if (options.tune_N) {
    b.n_min = kTunedNMin;
    b.n_max = kTunedNMax;
  }
  if (options.filter_order != 0 && !options.Tf) {
    b.tf_min = options.closed_loop.Ts;
    b.tf_max = options.tf_max ? *options.tf_max : b.td_max;
    if (!(b.tf_max > b.tf_min)) {
      throw InvalidInput(
          fmt::format("the tuned filter's range (Ts {:.6g} s, tf_max {:.6g} s) is empty; give "
                      "TuningOptions::tf_max above Ts, or a fixed TuningOptions::Tf",
                      b.tf_min, b.tf_max));
    }
  }
  if (scales) {
    std::string which;
    for (const auto& [name, given] : {std::pair{"kp_max", options.kp_max},
                                      std::pair{"ti_max", options.ti_max},
                                      std::pair{"td_max", options.td_max}}) {
      if (!given) which += (which.empty() ? "" : ", ") + std::string(name);
    }
    b.explanation = fmt::format(
        "the model has no phase crossover (no Ku, Tu for Eq. 15's bounds); default {} from {}: "
        "Kp (0, {:.6g}), Ti (0, {:.6g} s), Td (0, {:.6g} s)",
        which, scales->how, b.kp_max, b.ti_max, b.td_max);
  }
  return b;
}

LoopPerformance EvaluateController(const analysis::TransferFunction& plant, const PidGains& gains,
                                   const TuningOptions& options) {
  const analysis::LoopAnalysis a = ExactAnalysis(plant, gains, options);
  LoopPerformance p;
  p.stable = a.nyquist.stable;
  p.Ms = a.peaks.Ms;
  p.Mt = a.peaks.Mt;
  p.Mks = a.peaks.Mks;
  p.values = EvaluateObjectives(plant, gains, options.closed_loop);
  p.ise = p.values.setpoint_ise;
  return p;
}

namespace {

// The GA's variables for these options: Kp, Ti, Td, then b (set-point objectives), then
// ln Tf (a tuned filter: a time constant's scale matters, not its digits; a linear gene
// would put 96 % of the box above 4 Ts where tf_max is 100 Ts) or, for a tuned N, ln N
// (likewise: N 2 to 5 matters as much as 20 to 50); and the controller a point stands for.
struct Variables {
  std::vector<std::string> names;
  std::vector<double> lower, upper;
  bool tunes_b = false;
  bool tunes_filter = false;  // the last variable is ln Tf or ln N
  double b_fixed = 1.0;

  PidGains Gains(std::span<const double> x, const TuningOptions& options) const {
    const double b = tunes_b ? x[3] : b_fixed;
    const PidGains gains(x[0], x[1], x[2], b, options.tune_N ? Filter(x, options) : options.N);
    if (options.filter_order == 0) return gains;
    return gains.WithFilter({options.filter_order, Filter(x, options)});
  }
  /// The screen's `filter` (LoopScreen::Check): the measurement filter's Tf, or a tuned N.
  double Filter(std::span<const double> x, const TuningOptions& options) const {
    if (tunes_filter) return std::exp(x.back());
    return options.filter_order == 0 ? 0.0 : *options.Tf;
  }
  /// A variable's value in its own units (Tf for ln Tf, N for ln N).
  double Value(std::size_t k, double x) const {
    return tunes_filter && k + 1 == names.size() ? std::exp(x) : x;
  }
};

Variables VariablesFor(const TuningOptions& options, const TuningBounds& bounds) {
  Variables v;
  v.names = {"Kp", "Ti", "Td"};
  v.lower = {0.0, 0.0, 0.0};
  v.upper = {bounds.kp_max, bounds.ti_max, bounds.td_max};
  v.tunes_b = !IsLoadObjective(options.objective);
  v.b_fixed = std::min(1.0, options.b_max);
  if (v.tunes_b) {
    v.names.push_back("b");
    v.lower.push_back(0.0);
    v.upper.push_back(bounds.b_max);
  }
  if (options.tune_N) {
    v.tunes_filter = true;
    v.names.push_back("N");
    v.lower.push_back(std::log(bounds.n_min));
    v.upper.push_back(std::log(bounds.n_max));
  } else if (options.filter_order != 0 && !options.Tf) {
    v.tunes_filter = true;
    v.names.push_back("Tf");
    v.lower.push_back(std::log(bounds.tf_min));
    v.upper.push_back(std::log(bounds.tf_max));
  }
  return v;
}

// The limits a controller must meet, for messages: "Ms <= 1.4, Mks <= 10".
std::string LimitsText(const TuningOptions& options) {
  std::string text = fmt::format("Ms <= {}", options.ms_limit);
  if (options.mt_limit) text += fmt::format(", Mt <= {}", *options.mt_limit);
  if (options.mks_limit) text += fmt::format(", Mks <= {}", *options.mks_limit);
  return text;
}

bool MeetsLimits(const LoopPerformance& p, const TuningOptions& options) {
  if (!p.stable || !(p.Ms <= options.ms_limit)) return false;
  if (options.mt_limit && !(p.Mt <= *options.mt_limit)) return false;
  if (options.mks_limit && !(p.Mks && *p.Mks <= *options.mks_limit)) return false;
  return true;
}

}  // namespace

TuningResult TunePid(std::span<const analysis::TransferFunction> models,
                     const TuningOptions& options, const TuningProgress& progress) {
  ThrowIfInvalid(options);
  if (models.empty()) throw InvalidInput("no model to tune for");
  TuningResult result;
  if (!options.closed_loop.plant_input.IsIdentity()) {
    result.note = options.closed_loop.compensator
                      ? kLinearPartNote
                      : "Ms and margins are of the linear part; the dead zone and offset act "
                        "uncompensated in the simulated loop only";
  }
  result.bounds = ResolveBounds(models.front(), options);
  const TuningBounds& bounds = result.bounds;
  const LoopScreen::Range range{bounds.kp_max, bounds.ti_max, bounds.td_max};
  LoopScreen::Form form;
  form.filter_order = options.filter_order;
  form.N = options.tune_N ? bounds.n_max : options.N;
  form.tune_N = options.tune_N;
  form.tf_min = options.filter_order == 0 ? 0.0 : (options.Tf ? *options.Tf : bounds.tf_min);
  form.mt = options.mt_limit.has_value();
  form.mks = options.mks_limit.has_value();
  const bool load = IsLoadObjective(options.objective);
  const ClosedLoopOptions objective_loop =
      load ? LoadLoop(options.closed_loop) : options.closed_loop;
  std::vector<std::unique_ptr<ModelContext>> contexts;
  for (const auto& g : models) {
    contexts.push_back(std::make_unique<ModelContext>(
        ModelContext{LoopScreen(g, options.ms_loop, range, form, options.closed_loop.Ts),
                     TrackingCost(g, objective_loop)}));
  }
  const int threads = ResolveThreads(options.ga.threads);
  std::vector<double> lowest_ms(static_cast<std::size_t>(threads), HUGE_VAL);

  const Variables variables = VariablesFor(options, bounds);
  const std::vector<double>& lower = variables.lower;
  const std::vector<double>& upper = variables.upper;
  LoopScreen::Limits stop;  // the screen stops as soon as a candidate fails these
  stop.ms = options.ms_limit;
  if (options.mt_limit) stop.mt = *options.mt_limit;
  if (options.mks_limit) stop.mks = *options.mks_limit;
  const bool absolute = options.objective == TuningObjective::kSetpointIae ||
                        options.objective == TuningObjective::kLoadIae;
  auto cost = [&](std::span<const double> x, int worker) {
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (!(x[i] > lower[i] && x[i] < upper[i])) return HUGE_VAL;
    }
    const double filter = variables.Filter(x, options);
    double& low = lowest_ms[static_cast<std::size_t>(worker)];
    // The screen ends a scan at a grid value past a limit. Ms's is the larger of its limit
    // and the lowest stable Ms this worker has seen: a candidate ended there could not
    // lower it, so lowest_stable_ms stays exact; Mt's and Mks's only once a candidate met
    // Ms (one ended by them might have lowered it, which is then at most ms_limit).
    LoopScreen::Limits limits = stop;
    limits.ms = std::max(stop.ms, low);
    if (!(low <= options.ms_limit)) limits.mt = limits.mks = HUGE_VAL;
    for (const auto& c : contexts) {
      const LoopScreen::Verdict v = c->screen.Check(x[0], x[1], x[2], filter, &limits);
      if (!v.stable) return HUGE_VAL;
      low = std::min(low, v.Ms);
      if (v.Ms > options.ms_limit) return HUGE_VAL;
      if (options.mt_limit && v.Mt > *options.mt_limit) return HUGE_VAL;
      if (options.mks_limit && v.Mks > *options.mks_limit) return HUGE_VAL;
    }
    // IE = Ti/Kp is the same on every model.
    if (options.objective == TuningObjective::kLoadIe) return x[1] / x[0];
    const PidCoefficients coefficients =
        Discretize(variables.Gains(x, options), options.closed_loop.Ts);
    double worst = 0.0, sum = 0.0;
    for (const auto& c : contexts) {
      const double value =
          absolute ? c->cost.Evaluate(coefficients).iae : c->cost.Ise(coefficients);
      worst = std::max(worst, value);
      sum += value;
    }
    return options.robust_objective == RobustObjective::kWorstCase
               ? worst
               : sum / static_cast<double>(contexts.size());
  };

  GeneticOptions ga = options.ga;
  ga.threads = threads;
  result.ga = MinimizeGenetic(lower, upper, cost, ga, progress);
  result.ga_objective = result.ga.best_cost;
  const double lowest = *std::min_element(lowest_ms.begin(), lowest_ms.end());
  if (std::isfinite(lowest)) result.lowest_stable_ms = lowest;

  // Candidates, best first: the polished GA best, then the final population.
  std::vector<std::vector<double>> candidates;
  std::vector<double> candidate_costs;
  if (options.polish && std::isfinite(result.ga.best_cost)) {
    const auto at = [&](const std::vector<double>& x) { return cost(x, 0); };
    // The compass search for the paper's problem, within 2000 evaluations; the constrained
    // search within a third of the GA's evaluations (a third of its time), three times as
    // many for IE, whose evaluation is the screen alone (a tenth of a simulated one), where
    // the wedge between two peaks of |S| needs them (TuningOptimum.LoadIe... tests it).
    const bool papers_problem = options.objective == TuningObjective::kSetpointIse &&
                                options.filter_order == 0 && !options.tune_N && !options.mt_limit &&
                                !options.mks_limit;
    const std::size_t budget = papers_problem ? 2000
                               : options.objective == TuningObjective::kLoadIe
                                   ? 3 * result.ga.evaluations
                                   : result.ga.evaluations / 5;
    std::vector<double> polished = DirectSearch(result.ga.best, result.ga.best_cost, lower, upper,
                                                !papers_problem, budget, at);
    candidate_costs.push_back(cost(polished, 0));
    candidates.push_back(std::move(polished));
  }
  for (std::size_t i = 0; i < result.ga.final_population.size(); ++i) {
    candidates.push_back(result.ga.final_population[i]);
    candidate_costs.push_back(result.ga.final_costs[i]);
  }
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (!std::isfinite(candidate_costs[i])) continue;
    const std::vector<double>& x = candidates[i];
    const PidGains gains = variables.Gains(x, options);
    std::vector<LoopPerformance> performance;
    bool ok = true;
    for (const auto& g : models) {
      performance.push_back(EvaluateController(g, gains, options));
      ok = ok && MeetsLimits(performance.back(), options);
    }
    if (!ok) continue;
    result.termination = TuningTermination::kFeasibleController;
    result.gains = gains;
    result.objective = candidate_costs[i];
    result.per_model = std::move(performance);
    for (const auto& p : result.per_model) {
      result.Ms = std::max(result.Ms, p.Ms);
      result.Mt = std::max(result.Mt, p.Mt);
      if (p.Mks) result.Mks = std::max(result.Mks.value_or(0.0), *p.Mks);
    }
    result.ms_active = result.Ms >= (1.0 - kActiveFraction) * options.ms_limit;
    result.mt_active = options.mt_limit && result.Mt >= (1.0 - kActiveFraction) * *options.mt_limit;
    result.mks_active = options.mks_limit && result.Mks &&
                        *result.Mks >= (1.0 - kActiveFraction) * *options.mks_limit;
    for (std::size_t v = 0; v < x.size(); ++v) {
      const double span = upper[v] - lower[v];
      if (x[v] <= lower[v] + kActiveFraction * span) {
        result.active_bounds.push_back({variables.names[v], false, variables.Value(v, lower[v])});
      }
      if (x[v] >= upper[v] - kActiveFraction * span) {
        result.active_bounds.push_back({variables.names[v], true, variables.Value(v, upper[v])});
      }
    }
    return result;
  }
  result.message = fmt::format(
      "no stable controller with {} in Kp (0, {:.4g}), Ti (0, {:.4g} s), Td (0, {:.4g} s), "
      "b (0, {:.4g}){} after {} evaluations ({}); relax TuningOptions::ms_limit{} or widen the "
      "bounds (TuningOptions::kp_max, TuningOptions::ti_max, TuningOptions::td_max, "
      "TuningOptions::b_max{})",
      LimitsText(options), bounds.kp_max, bounds.ti_max, bounds.td_max, bounds.b_max,
      options.tune_N ? fmt::format(", N ({:.4g}, {:.4g})", bounds.n_min, bounds.n_max)
      : variables.tunes_filter
          ? fmt::format(", Tf ({:.4g} s, {:.4g} s)", bounds.tf_min, bounds.tf_max)
          : std::string(),
      result.ga.evaluations,
      result.lowest_stable_ms
          ? fmt::format("the most robust stable candidate had Ms {:.4g}", *result.lowest_stable_ms)
          : std::string("none was stable"),
      std::string(options.mt_limit ? ", TuningOptions::mt_limit" : "") +
          (options.mks_limit ? ", TuningOptions::mks_limit" : ""),
      variables.tunes_filter && !options.tune_N ? ", TuningOptions::tf_max" : "");
  return result;
}

}  // namespace identune::design
