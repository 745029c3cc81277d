// Tuning the refined PID by the paper's genetic algorithm (its Section IV.4): minimise the
// tracking error of the sampled-data loop (Eq. 14, tracking_cost.h) over Kp, Ti, Td, b
// within the bounds of Eq. 15, subject to closed-loop stability and Ms <= ms (Eqs. 16-17,
// exact deadtime), with N fixed.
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

namespace identune::design {

enum class RobustObjective { kWorstCase, kMean };

struct TuningOptions {
  double ms_limit = 1.4;  ///< > 1
  double N = 10.0;        ///< derivative filter, fixed, > 0
  /// The loop the objective simulates (Ts, horizon_s, reference): noise-free and without
  /// load disturbance (noise_sd and load_disturbance 0), as TrackingCost scores it.
  ClosedLoopOptions closed_loop;
  std::optional<double> kp_max, ti_max, td_max;  ///< override Ku, Tu, Tu
  double b_max = 1.0;
  LoopScreen::Loop ms_loop = LoopScreen::Loop::kContinuous;
  RobustObjective objective = RobustObjective::kWorstCase;
  bool polish = true;
  GeneticOptions ga;

  bool IsValid(std::string* why) const;
};

struct TuningBounds {
  double kp_max = 0.0, ti_max = 0.0, td_max = 0.0, b_max = 0.0;
  std::optional<double> Ku, Tu_s;  ///< of the nominal (first) model
};

/// The tuner's defaults for one plant. @throws identune::InvalidInput when a bound is
/// neither given nor defined (no phase crossover: no Ku, Tu), naming the option field
/// ("give TuningOptions::kp_max").
TuningBounds ResolveBounds(const analysis::TransferFunction& plant, const TuningOptions& options);

struct LoopPerformance {
  double ise = 0.0;
  double Ms = 0.0;  ///< of the loop the options select (continuous or sampled), exact
  bool stable = false;
};

/// The performance of `gains` on `plant` under `options` (ISE, exact Ms, Nyquist).
LoopPerformance EvaluateController(const analysis::TransferFunction& plant, const PidGains& gains,
                                   const TuningOptions& options);

struct ActiveBound {
  std::string parameter;  ///< Kp, Ti, Td, b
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
  /// Whether `gains` holds the tuned controller.
  bool IsSolutionUsable() const { return termination == TuningTermination::kFeasibleController; }
  std::optional<PidGains> gains;
  double objective = 0.0;     ///< worst-case or mean ISE over the models
  double ga_objective = 0.0;  ///< the GA's own best, before the polish
  double Ms = 0.0;            ///< largest over the models
  std::vector<LoopPerformance> per_model;
  TuningBounds bounds;
  std::vector<ActiveBound> active_bounds;  ///< within 1 % of the range of a bound
  bool ms_active = false;                  ///< Ms within 1 % of the limit
  std::optional<double> lowest_stable_ms;  ///< over every screened candidate
  GeneticResult ga;
};

using TuningProgress = std::function<void(int generation, double best_ise)>;

/// @param models  one or more plants; the first is nominal (it sets the default bounds)
/// @throws identune::InvalidInput for invalid options or models; infeasibility is a result.
TuningResult TunePid(std::span<const analysis::TransferFunction> models,
                     const TuningOptions& options, const TuningProgress& progress = {});

}  // namespace identune::design
