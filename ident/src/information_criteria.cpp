#include "identune/ident/information_criteria.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "identune/analysis/error.h"

namespace identune::ident {

InformationCriteria ComputeInformationCriteria(double sum_squared_residuals, std::size_t samples,
                                               int parameters) {
  if (!std::isfinite(sum_squared_residuals) || sum_squared_residuals < 0.0) {
    throw InvalidInput(fmt::format("sum of squared residuals must be finite and >= 0, got {}",
                                   sum_squared_residuals));
  }
  if (parameters < 0) {
    throw InvalidInput(fmt::format("number of parameters must be >= 0, got {}", parameters));
  }
  if (samples <= static_cast<std::size_t>(parameters) + 1) {
    throw InvalidInput(
        fmt::format("information criteria need more than parameters + 1 = {} samples, got {}",
                    parameters + 1, samples));
  }
  const double n = static_cast<double>(samples);
  const double d = static_cast<double>(parameters);
  InformationCriteria ic;
  ic.mse = sum_squared_residuals / n;
  const double log_likelihood_term = n * std::log(std::max(ic.mse, kInformationCriteriaLossFloor)) +
                                     n * (std::log(2.0 * std::numbers::pi) + 1.0);
  ic.aic = log_likelihood_term + 2.0 * d;
  ic.aicc = ic.aic + 2.0 * d * (d + 1.0) / (n - d - 1.0);
  ic.bic = log_likelihood_term + d * std::log(n);
  ic.fpe = ic.mse * (1.0 + d / n) / (1.0 - d / n);
  return ic;
}

}  // namespace identune::ident
