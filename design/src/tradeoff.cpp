#include "identune/design/tradeoff.h"

#include <fmt/format.h>

#include <cmath>

#include "identune/analysis/error.h"

namespace identune::design {

std::vector<double> TradeoffLimits(TradeoffLimit limit, double center, int count) {
  const double floor = limit == TradeoffLimit::kMs ? 1.0 : 0.0;
  if (count < 2) throw InvalidInput(fmt::format("trade-off points {} is below 2", count));
  if (!std::isfinite(center) || !(center > floor)) {
    throw InvalidInput(fmt::format("trade-off centre {} is not above {}", center, floor));
  }
  constexpr double kFactor = 4.0;
  const double span = center - floor;
  std::vector<double> limits;
  for (int i = 0; i < count; ++i) {
    const double exponent = -1.0 + 2.0 * static_cast<double>(i) / static_cast<double>(count - 1);
    limits.push_back(floor + span * std::pow(kFactor, exponent));
  }
  return limits;
}

TradeoffFront SweepTradeoff(std::span<const analysis::TransferFunction> models,
                            const TuningOptions& options, TradeoffLimit limit,
                            std::span<const double> limits,
                            const std::function<void(int, int)>& done) {
  TradeoffFront front;
  front.limit = limit;
  const int total = static_cast<int>(limits.size());
  for (const double value : limits) {
    TuningOptions point_options = options;
    if (limit == TradeoffLimit::kMs) {
      point_options.ms_limit = value;
    } else {
      point_options.mks_limit = value;
    }
    const TuningResult r = TunePid(models, point_options);
    TradeoffPoint p;
    p.limit = value;
    p.feasible = r.IsSolutionUsable();
    if (p.feasible) {
      p.objective = r.objective;
      p.Ms = r.Ms;
      p.Mt = r.Mt;
      p.Mks = r.Mks;
      p.gains = r.gains;
    }
    front.points.push_back(p);
    if (done) done(static_cast<int>(front.points.size()), total);
  }
  return front;
}

}  // namespace identune::design
