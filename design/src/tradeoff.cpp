#include "identune/design/tradeoff.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <mutex>

#include "identune/analysis/error.h"
#include "identune/design/genetic_algorithm.h"
#include "worker_pool.h"

namespace identune::design {

std::vector<double> GeometricLimits(double lo, double hi, int count) {
  if (count < 2) throw InvalidInput(fmt::format("trade-off points {} is below 2", count));
  if (!(lo > 0.0 && lo < hi && std::isfinite(hi))) {
    throw InvalidInput(fmt::format("trade-off range ({}, {}) is not 0 < lo < hi", lo, hi));
  }
  std::vector<double> limits;
  for (int i = 0; i < count; ++i) {
    const double f = static_cast<double>(i) / static_cast<double>(count - 1);
    limits.push_back(lo * std::pow(hi / lo, f));
  }
  return limits;
}

std::vector<double> TradeoffLimits(TradeoffLimit limit, double center, int count) {
  const double floor = limit == TradeoffLimit::kMs ? 1.0 : 0.0;
  if (count < 2) throw InvalidInput(fmt::format("trade-off points {} is below 2", count));
  if (!std::isfinite(center) || !(center > floor)) {
    throw InvalidInput(fmt::format("trade-off centre {} is not above {}", center, floor));
  }
  constexpr double kFactor = 4.0;
  const double span = center - floor;
  std::vector<double> limits;
  for (const double v : GeometricLimits(span / kFactor, span * kFactor, count)) {
    limits.push_back(floor + v);
  }
  return limits;
}

double MksFloor(std::span<const analysis::TransferFunction> models) {
  double floor = 0.0;
  for (const auto& g : models) {
    const auto K = g.StaticGain();
    if (K && *K != 0.0) floor = std::max(floor, 1.0 / std::abs(*K));
  }
  return floor;
}

TradeoffFront SweepTradeoff(std::span<const analysis::TransferFunction> models,
                            const TuningOptions& options, TradeoffLimit limit,
                            std::span<const double> limits,
                            const std::function<void(int, int)>& done) {
  TradeoffFront front;
  front.limit = limit;
  front.points.resize(limits.size());
  const int total = static_cast<int>(limits.size());
  // The points run side by side, one thread each: a tuning's serial parts (the polish, the
  // confirmation) then overlap, and each result is the same for any thread count (the GA's
  // is bit-identical for any, genetic_algorithm.h).
  const int threads = std::min(ResolveThreads(options.ga.threads), std::max(total, 1));
  detail::WorkerPool pool(threads);
  std::mutex progress;
  int finished = 0;
  pool.ParallelFor(limits.size(), [&](std::size_t i, int /*worker*/) {
    TuningOptions point_options = options;
    point_options.ga.threads = 1;
    if (limit == TradeoffLimit::kMs) {
      point_options.ms_limit = limits[i];
    } else {
      point_options.mks_limit = limits[i];
    }
    const TuningResult r = TunePid(models, point_options);
    TradeoffPoint& p = front.points[i];
    p.limit = limits[i];
    p.feasible = r.IsSolutionUsable();
    if (p.feasible) {
      p.objective = r.objective;
      p.Ms = r.Ms;
      p.Mt = r.Mt;
      p.Mks = r.Mks;
      p.gains = r.gains;
    }
    const std::lock_guard lock(progress);
    ++finished;
    if (done) done(finished, total);
  });
  return front;
}

}  // namespace identune::design
