#include "identune/ident/residual_analysis.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string_view>

#include "centred_signal.h"
#include "identune/analysis/error.h"

namespace identune::ident {
namespace {

using internal::LaggedDot;

}  // namespace

ResidualTest TestResiduals(std::span<const double> residuals, std::span<const double> input,
                           int max_lag) {
  if (residuals.size() != input.size()) {
    throw InvalidInput(
        fmt::format("residual test needs equal records, got {} residuals and {} "
                    "input samples",
                    residuals.size(), input.size()));
  }
  if (max_lag < 1) {
    throw InvalidInput(fmt::format("residual test max_lag must be >= 1, got {}", max_lag));
  }
  const std::size_t n = residuals.size();
  if (n < 4 * static_cast<std::size_t>(max_lag)) {
    throw InvalidInput(
        fmt::format("residual test with max_lag {} needs at least 4 max_lag = {} samples, got {}",
                    max_lag, 4 * max_lag, n));
  }
  const std::vector<double> e = internal::Centred(residuals, "residual", "residual test");
  const std::vector<double> u = internal::Centred(input, "input", "residual test");
  const double energy_e = LaggedDot(e, e, 0);
  const double energy_u = LaggedDot(u, u, 0);
  const double scale_eu = std::sqrt(energy_e * energy_u);
  const auto lags = static_cast<std::size_t>(max_lag);

  ResidualTest test;
  test.band_99 = 2.576 / std::sqrt(static_cast<double>(n));
  test.autocorrelation.resize(lags + 1);
  test.autocorrelation[0] = 1.0;
  for (std::size_t tau = 1; tau <= lags; ++tau) {
    test.autocorrelation[tau] = LaggedDot(e, e, tau) / energy_e;
    if (std::abs(test.autocorrelation[tau]) > test.band_99) ++test.autocorrelation_lags_outside;
  }
  test.cross_correlation.resize(2 * lags + 1);
  for (std::size_t tau = 0; tau <= lags; ++tau) {
    // r_eu(+tau) = sum e[k+tau] u[k]; r_eu(-tau) = sum e[k] u[k+tau].
    test.cross_correlation[lags + tau] = LaggedDot(e, u, tau) / scale_eu;
    test.cross_correlation[lags - tau] = LaggedDot(u, e, tau) / scale_eu;
  }
  test.cross_correlation_lags_outside =
      static_cast<int>(std::count_if(test.cross_correlation.begin(), test.cross_correlation.end(),
                                     [&](double r) { return std::abs(r) > test.band_99; }));
  return test;
}

}  // namespace identune::ident
