#include "identune/ident/fit_metrics.h"

#include <fmt/format.h>

#include <cmath>
#include <cstddef>

#include "identune/analysis/error.h"

namespace identune::ident {

double FitPercent(std::span<const double> measured, std::span<const double> simulated) {
  if (measured.size() != simulated.size() || measured.empty()) {
    throw InvalidInput(fmt::format("fit needs equal non-empty records, got {} and {} samples",
                                   measured.size(), simulated.size()));
  }
  double mean = 0.0;
  for (const double v : measured) mean += v;
  mean /= static_cast<double>(measured.size());
  double error = 0.0, spread = 0.0;
  for (std::size_t k = 0; k < measured.size(); ++k) {
    error += (measured[k] - simulated[k]) * (measured[k] - simulated[k]);
    spread += (measured[k] - mean) * (measured[k] - mean);
  }
  if (spread == 0.0) throw InvalidInput("fit is undefined: the measured output is constant");
  return 100.0 * (1.0 - std::sqrt(error / spread));
}

}  // namespace identune::ident
