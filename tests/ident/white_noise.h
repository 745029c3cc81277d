// Test helper: seeded white Gaussian noise, the same on every platform (analysis::Random).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "identune/analysis/random.h"

namespace identune::ident::testing {

inline std::vector<double> WhiteNoise(std::size_t n, std::uint64_t seed, double sd = 1.0) {
  analysis::Random random(seed);
  std::vector<double> x(n);
  for (double& v : x) v = sd * random.Normal();
  return x;
}

}  // namespace identune::ident::testing
