// Tuning the refined PID by the paper's genetic algorithm (its Section IV.4): minimise the
// tracking error of the sampled-data loop (Eq. 14, tracking_cost.h) over Kp, Ti, Td, b
// within the bounds of Eq. 15, subject to closed-loop stability and Ms <= ms (Eqs. 16-17,
// exact deadtime), with N fixed. That is the default; beyond the paper:
//  - objective (tuning_objective.h): the set-point ISE (Eq. 14) or IAE, the load step's
//    IAE or ISE, or IE = Ti/Kp (maximise ki); with a load objective b is not tuned (it
//    does not act on the load response) and is min(1, b_max);
//  - a measurement filter (filter_order 1 or 2, refined_pid.h): Tf tuned in
//    (Ts, tf_max), tf_max defaulting to td_max, or fixed (TuningOptions::Tf); N no longer
//    acts;
//  - or N tuned (tune_N, without a measurement filter) in (kTunedNMin, kTunedNMax);
//  - Mt = max |T| <= mt_limit and Mks = max |C S| <= mks_limit (noise to control, u per
//    unit of y), exact with the deadtime, on the loop ms_loop selects, screened and
//    confirmed as Ms is.
// The GA's variables are Kp, Ti, Td, then b (set-point objectives), then ln Tf (a tuned
// filter) or ln N (a tuned N): the default's four, in the paper's order, so its result is
// unchanged.
//
//   TuningOptions options;                          // ms 1.4, Table 2 GA settings
//   const TuningResult r = TunePid({plant}, options);
//   if (r.IsSolutionUsable()) use(*r.gains);        // r.objective, r.Ms, r.active_bounds
//
// Fitness is 1/ISE, 0 when the loop is unstable, a parameter is out of bounds or Ms > ms;
// the GA minimises the ISE with +inf for those, which ranks identically. Bounds default
// to Eq. 15: 0 < Kp < Ku, 0 < Ti < Tu, 0 < Td < Tu, 0 < b < b_max, Ku and Tu from the
// (first) model's phase crossover. Note that the paper's own Table 3 controller
// (Ti = 0.52 s, b = 1.67) lies outside these bounds for its model (Tu = 0.10 s).
//
// A model without a phase crossover (first order without deadtime, a zero that keeps the
// phase above -180 deg) has no Ku, Tu; its default bounds come from its own time scales
// instead (ResolveBounds, the rule there), and TuningBounds::explanation says so.
//
// A plant with an input characteristic (dead zone, offset: TuningOptions::closed_loop's
// plant_input, usually with its compensator): the ISE is of the loop with the dead zone,
// the offset and the compensator (closed_loop.h); Ms, the Nyquist verdict and the bounds
// are of the linear part G(s) e^(-theta s) with the compensation taken as exact, which
// TuningResult::note says (kLinearPartNote). With several models they all share that one
// input characteristic. Integrating plants (a pole at 0) need nothing special: with
// deadtime they have a phase crossover (Eq. 15), without it the time-scale rule applies.
//
// Robust tuning: with several models (a fit's orders, covariance draws) one controller is
// tuned for all; Ms <= ms must hold for each, and the objective is the worst-case ISE
// (default) or the mean. Feasibility is screened fast (loop_screen.h); the answer is then
// confirmed with the full loop analysis on every model, and the first candidate of the
// final population that passes is returned. A final local polish (compass search from the
// GA's best, on the same cost; off with TuningOptions::polish = false) takes the answer onto
// the active constraint, which a binary GA approaches slowly, as MATLAB ga's hybrid
// function does. Messages name option fields (TuningOptions::kp_max), never CLI flags.
#pragma once

#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "identune/analysis/transfer_function.h"
#include "identune/design/closed_loop.h"
#include "identune/design/genetic_algorithm.h"
#include "identune/design/loop_screen.h"
#include "identune/design/refined_pid.h"
#include "identune/design/tuning_objective.h"

namespace identune::design {

enum class RobustObjective { kWorstCase, kMean };

/// A tuned N's range: the usual 2 to 20 of Astrom and Hagglund (Advanced PID Control,
/// 2006), with room above to 100. A fixed range, not one from the plant's time scales, so
/// that it holds the paper's N = 10 whatever Td and Ts: `--N tune` can only improve on the
/// default. (A range of Td/N in (Ts, Td's bound) left N = 10 out wherever the optimum's Td
/// was under 10 Ts, and tuned N then did worse than the default.) Without a noise limit
/// (mks_limit) the fastest filter wins and N ends on kTunedNMax.
inline constexpr double kTunedNMin = 2.0;
inline constexpr double kTunedNMax = 100.0;

struct TuningOptions {
  double ms_limit = 1.4;  ///< > 1
  std::optional<double> mt_limit;   ///< max |T|, >= 1 (T(0) = 1 with integral action)
  std::optional<double> mks_limit;  ///< max |C S|, > 0 [u per unit of y]
  TuningObjective objective = TuningObjective::kSetpointIse;
  double N = 10.0;  ///< derivative filter, fixed, > 0 (acts with filter_order 0, not tune_N)
  /// Tune N as well (filter_order 0 only), in (kTunedNMin, kTunedNMax) (TuningBounds::n_min,
  /// n_max); `N` is then not used.
  bool tune_N = false;
  int filter_order = 0;          ///< measurement filter: 0 none, 1 or 2
  std::optional<double> Tf;      ///< the filter's time constant, fixed [s] > 0; absent: tuned
  std::optional<double> tf_max;  ///< the tuned Tf's upper bound [s]; default td_max
  /// The loop the objective simulates (Ts, horizon_s, reference): noise-free and without
  /// load disturbance (noise_sd and load_disturbance 0), as TrackingCost scores it.
  ClosedLoopOptions closed_loop;
  std::optional<double> kp_max, ti_max, td_max;  ///< override Ku, Tu, Tu
  double b_max = 1.0;
  LoopScreen::Loop ms_loop = LoopScreen::Loop::kContinuous;
  RobustObjective robust_objective = RobustObjective::kWorstCase;
  bool polish = true;
  GeneticOptions ga;

  bool IsValid(std::string* why) const;
};

struct TuningBounds {
  double kp_max = 0.0, ti_max = 0.0, td_max = 0.0, b_max = 0.0;
  /// The tuned measurement filter's range (Ts, tf_max) [s]; both 0 without one.
  double tf_min = 0.0, tf_max = 0.0;
  /// A tuned N's range (kTunedNMin, kTunedNMax); both 0 without one.
  double n_min = 0.0, n_max = 0.0;
  std::optional<double> Ku, Tu_s;  ///< of the nominal (first) model
  /// Empty with Eq. 15's bounds (or all given); otherwise which defaults came from the
  /// model's time scales and how, in one line for a person to read.
  std::string explanation;
};

/// The tuner's defaults for one plant; a bound given in `options` is kept as given.
///
/// With a phase crossover: Eq. 15, kp_max = Ku, ti_max = td_max = Tu.
///
/// Without one (no Ku, Tu), from the model's time scales, with the effective deadtime
/// theta_e = theta + Ts/2 (the zero-order hold adds half a sample; Ts of
/// TuningOptions::closed_loop) so that a plant without deadtime still has one:
///  - a stable plant with finite static gain, reduced to K e^(-theta s)/(tau s + 1) as
///    ApproximateFopdt (tuning_rules.h) does: kp_max = 5 Kc with the SIMC gain
///    Kc = tau/(|K| (tau_c + theta_e)), tau_c = theta_e (Skogestad's tight setting: the
///    bound leaves room for five times the most aggressive classical gain, and it is the
///    gain near which the sampled loop of a first-order plant turns deadbeat and then
///    unstable); ti_max = 2 (tau + theta_e) and td_max = tau + theta_e (twice and once the
///    average residence time: every classical rule's Ti and Td lie below it);
///  - an integrating plant K'/s G0(s) (one pole at 0, G0 stable with finite gain K'), its
///    lags counted as deadtime, theta_e = theta + tau0 + theta0 + Ts/2 with G0's first-order
///    approximation tau0, theta0 (0, 0 for G0 constant): kp_max = 5 Kc with the SIMC gain
///    Kc = 1/(|K'| (tau_c + theta_e)), tau_c = theta_e; ti_max = 16 theta_e (twice SIMC's
///    Ti = 4 (tau_c + theta_e)); td_max = 2 theta_e.
/// @throws identune::InvalidInput when a bound is neither given nor defined by either rule
///         (e.g. an unstable plant without phase crossover), naming the option field
///         ("give TuningOptions::kp_max"), and for a tuned filter whose tf_max is not above Ts.
/// With a tuned filter also tf_min = Ts (a filter faster than one sample does not filter the
/// sampled measurement) and tf_max = TuningOptions::tf_max, else td_max; with a tuned N,
/// n_min = kTunedNMin and n_max = kTunedNMax.
TuningBounds ResolveBounds(const analysis::TransferFunction& plant, const TuningOptions& options);

struct LoopPerformance {
  double ise = 0.0;           ///< the set-point ISE (Eq. 14), values.setpoint_ise
  double Ms = 0.0;            ///< of the loop the options select (continuous or sampled), exact
  double Mt = 0.0;            ///< max |T|, same loop
  std::optional<double> Mks;  ///< max |C S|, same loop (absent where AnalyzeLoop gives none)
  bool stable = false;
  ObjectiveValues values;  ///< every objective, TuningOptions::objective's among them
};

/// The performance of `gains` on `plant` under `options` (every objective, exact Ms, Mt,
/// Mks, Nyquist).
LoopPerformance EvaluateController(const analysis::TransferFunction& plant, const PidGains& gains,
                                   const TuningOptions& options);

struct ActiveBound {
  std::string parameter;  ///< Kp, Ti, Td, b, Tf, N
  bool upper = true;
  double bound = 0.0;
};

/// How a tuning ended.
enum class TuningTermination {
  kFeasibleController,    ///< a controller met every constraint on every model (confirmed
                          ///< by the full loop analysis)
  kNoFeasibleController,  ///< none did; `message` says what was tried and what to relax
};

/// The outcome, as Ceres's Solver::Summary reports one: check IsSolutionUsable() before
/// `gains`.
struct TuningResult {
  TuningTermination termination = TuningTermination::kNoFeasibleController;
  std::string message;  ///< when infeasible: what was tried and what to relax
  /// With an input characteristic (TuningOptions::closed_loop.plant_input not the
  /// identity): kLinearPartNote, or that the dead zone was left uncompensated; else empty.
  std::string note;
  /// Whether `gains` holds the tuned controller.
  bool IsSolutionUsable() const { return termination == TuningTermination::kFeasibleController; }
  std::optional<PidGains> gains;
  double objective = 0.0;     ///< worst-case or mean of TuningOptions::objective over the models
  double ga_objective = 0.0;  ///< the GA's own best, before the polish
  double Ms = 0.0;            ///< largest over the models
  double Mt = 0.0;            ///< largest over the models
  std::optional<double> Mks;  ///< largest over the models
  std::vector<LoopPerformance> per_model;
  TuningBounds bounds;
  std::vector<ActiveBound> active_bounds;  ///< within 1 % of the range of a bound
  bool ms_active = false;                  ///< Ms within 1 % of the limit
  bool mt_active = false;                  ///< Mt within 1 % of mt_limit (when given)
  bool mks_active = false;                 ///< Mks within 1 % of mks_limit (when given)
  /// Over every screened candidate; where that is at most ms_limit, over those the Mt and
  /// Mks limits did not end early (the screen's scan stops at a value past a limit).
  std::optional<double> lowest_stable_ms;
  GeneticResult ga;
};

using TuningProgress = std::function<void(int generation, double best_objective)>;

/// @param models  one or more plants; the first is nominal (it sets the default bounds)
/// @throws identune::InvalidInput for invalid options or models; infeasibility is a result.
TuningResult TunePid(std::span<const analysis::TransferFunction> models,
                     const TuningOptions& options, const TuningProgress& progress = {});

}  // namespace identune::design
