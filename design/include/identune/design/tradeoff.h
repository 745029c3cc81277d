// The trade-off front of a tuning: the best objective as a function of one limit, Ms
// (robustness) or Mks (noise sensitivity, max |C S|), each point a full TunePid with the
// other options unchanged. It shows what each unit of robustness or noise sensitivity buys.
//
//   const std::vector<double> limits = TradeoffLimits(TradeoffLimit::kMks, 10.0, 10);
//   const TradeoffFront front = SweepTradeoff(models, options, TradeoffLimit::kMks, limits);
//   for (const TradeoffPoint& p : front.points) if (p.feasible) plot(p.limit, p.objective);
#pragma once

#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "identune/analysis/transfer_function.h"
#include "identune/design/pid_tuner.h"
#include "identune/design/refined_pid.h"

namespace identune::design {

enum class TradeoffLimit { kMs, kMks };

struct TradeoffPoint {
  double limit = 0.0;     ///< the Ms or Mks limit of this tuning
  bool feasible = false;  ///< TuningResult::IsSolutionUsable()
  /// Of the feasible controller: its objective (TuningResult::objective) and exact peaks.
  double objective = 0.0;
  double Ms = 0.0, Mt = 0.0;
  std::optional<double> Mks;
  std::optional<PidGains> gains;
};

struct TradeoffFront {
  TradeoffLimit limit = TradeoffLimit::kMs;
  std::vector<TradeoffPoint> points;  ///< in the order of the limits given
};

/// `count` limits spaced geometrically around `center`, a factor 4 below and above it: for
/// Mks center/4 .. 4 center; for Ms the same in Ms - 1 (1 + (center - 1)/4 .. 1 + 4 (center
/// - 1)), since Ms >= 1 always. Ascending. @throws identune::InvalidInput for count < 2 or a
/// center not finite and above the limit's floor (0 for Mks, 1 for Ms).
std::vector<double> TradeoffLimits(TradeoffLimit limit, double center, int count);

/// The floor of Mks for a controller with integral action: as w -> 0+ C S -> 1/G(0), so
/// Mks >= 1/|G(0)| on every model (the largest over them); 0 when every model integrates.
double MksFloor(std::span<const analysis::TransferFunction> models);

/// `count` limits spaced geometrically from lo to hi, ascending. @throws
/// identune::InvalidInput for count < 2 or not 0 < lo < hi (finite).
std::vector<double> GeometricLimits(double lo, double hi, int count);

/// One TunePid per limit, `options` with ms_limit or mks_limit set to it, the points in
/// parallel on options.ga.threads threads (each tuning on one; the results do not depend
/// on the count). `done(k, n)` after the k-th point to finish, called from the worker that
/// finished it, one call at a time. @throws identune::InvalidInput as TunePid.
TradeoffFront SweepTradeoff(std::span<const analysis::TransferFunction> models,
                            const TuningOptions& options, TradeoffLimit limit,
                            std::span<const double> limits,
                            const std::function<void(int, int)>& done = {});

}  // namespace identune::design
