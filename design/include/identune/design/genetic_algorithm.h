// The genetic algorithm of the paper's Section IV.4 (its Table 2 settings are the
// defaults), written as a general bounded minimiser so that the tuner is one cost
// function on top of it.
//
//   GeneticOptions options;                     // population 100, 200 generations, ...
//   const GeneticResult r = MinimizeGenetic(lower, upper, cost, options);
//   if (r.IsSolutionUsable()) use(r.best);      // r.best_cost, r.history, r.message
//
// Encoding: Gray-coded binary, `bits` per variable, as the MATLAB GA toolbox of
// Chipperfield et al. that GA tuning papers of the time used. Gene k of a variable maps to
// lower + (upper - lower) (k + 1/2) / 2^bits, so a candidate is never on a bound (Eq. 15's
// bounds are open). With the paper's 1 % mutation rate per bit and 4 variables of 20 bits,
// an offspring carries 0.8 flipped bits on average: enough exploration for a binary GA,
// where the same rate per real-coded gene would be almost none.
// Each generation:
//   1. linear ranking with selective pressure SP (the paper's "sensitivity 2.0", our
//      reading): the i-th worst of n gets fitness 2 - SP + 2 (SP - 1) i/(n - 1); equal costs
//      share their ranks' mean, so all infeasible candidates (cost +inf) weigh the same;
//   2. stochastic universal sampling of n - elite parents, shuffled;
//   3. single-point crossover of consecutive pairs with probability `crossover`;
//   4. every bit flipped with probability `mutation`;
//   5. the `elite` best of the old generation join unchanged.
// Costs are cached by genome: an unchanged child is not evaluated again (it is the same
// point), which the `evaluations` count shows. New points of a generation are evaluated in
// parallel; every random draw happens on the calling thread and every cost depends only on
// its point, so the result is bit-identical for any number of threads.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace identune::design {

struct GeneticOptions {
  int population = 100;             ///< >= 2
  int generations = 200;            ///< >= 0
  double crossover = 0.4;           ///< probability per pair, [0, 1]
  double mutation = 0.01;           ///< probability per bit, [0, 1]
  double selective_pressure = 2.0;  ///< linear ranking, [1, 2]
  std::uint64_t seed = 1;
  int bits = 20;    ///< per variable, 2..31
  int elite = 1;    ///< best individuals kept, 0..population-1
  int threads = 0;  ///< cost evaluations in parallel; 0: all cores

  /// Names the first rule broken, e.g. "population 1 is below 2".
  bool IsValid(std::string* why) const;
};

/// How a run ended. The GA has one stopping rule, the generation count; what varies is
/// whether it found a point of finite cost.
enum class GeneticTermination {
  kMaxGenerations,   ///< every generation ran; the best point's cost is finite
  kNoFeasiblePoint,  ///< every generation ran; every point evaluated cost +infinity
};

/// The outcome, as Ceres's Solver::Summary reports one: `termination`, a one-line
/// `message`, and IsSolutionUsable() before `best` is used.
struct GeneticResult {
  GeneticTermination termination = GeneticTermination::kNoFeasiblePoint;
  std::string message;
  /// Whether `best` has a finite cost.
  bool IsSolutionUsable() const { return termination == GeneticTermination::kMaxGenerations; }

  std::vector<double> best;
  double best_cost = 0.0;
  /// history[g]: best cost after generation g (g = 0 the initial population).
  std::vector<double> history;
  std::size_t evaluations = 0;  ///< distinct points whose cost was computed
  /// The last generation, best first (ties in the order they were bred).
  std::vector<std::vector<double>> final_population;
  std::vector<double> final_costs;
};

/// cost(x, worker): the value to minimise at x (+infinity when infeasible); called
/// concurrently from `threads` workers, worker in [0, threads) naming the caller so that
/// it can use per-worker scratch. Must depend on x only.
using GeneticCost = std::function<double(std::span<const double> x, int worker)>;
/// Called on the calling thread after each generation (0 = the initial population).
using GeneticProgress = std::function<void(int generation, double best_cost)>;

/// Worker threads MinimizeGenetic uses for `threads` (0: hardware concurrency).
int ResolveThreads(int threads);

/// @throws identune::InvalidInput for invalid options or bounds (finite, lower < upper,
///         same length >= 1); rethrows what `cost` throws.
GeneticResult MinimizeGenetic(std::span<const double> lower, std::span<const double> upper,
                              const GeneticCost& cost, const GeneticOptions& options,
                              const GeneticProgress& progress = {});

}  // namespace identune::design
