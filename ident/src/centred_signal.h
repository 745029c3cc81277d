// Correlations of mean-removed signals, for residual_analysis.cpp.
#pragma once

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <string_view>
#include <vector>

#include "identune/analysis/error.h"

namespace identune::ident::internal {

/// The signal minus its mean, after checking it is finite and not constant. `operation`
/// names the caller in the message ("residual test", "spectral analysis").
inline std::vector<double> Centred(std::span<const double> x, std::string_view name,
                                   std::string_view operation) {
  for (std::size_t k = 0; k < x.size(); ++k) {
    if (!std::isfinite(x[k])) {
      throw InvalidInput(fmt::format("{}[{}] = {} is not a finite number", name, k, x[k]));
    }
  }
  const auto [low, high] = std::minmax_element(x.begin(), x.end());
  if (*low == *high) {
    throw InvalidInput(
        fmt::format("{} is undefined: the {} is constant ({})", operation, name, *low));
  }
  double mean = 0.0;
  for (const double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  std::vector<double> centred(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) centred[k] = x[k] - mean;
  return centred;
}

/// sum_k a[k + lag] b[k] over the k with both indices in range; lag >= 0.
inline double LaggedDot(const std::vector<double>& a, const std::vector<double>& b,
                        std::size_t lag) {
  double sum = 0.0;
  for (std::size_t k = 0; k + lag < a.size(); ++k) sum += a[k + lag] * b[k];
  return sum;
}

}  // namespace identune::ident::internal
