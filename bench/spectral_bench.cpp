// Empirical frequency response speed: Blackman-Tukey estimate from 10^5 samples at 200
// log-spaced frequencies with a Hann lag window of M = 30 (what `identune fit` computes
// once per recording to compare fitted models with).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "identune/ident/spectral_analysis.h"

namespace {

void BM_EstimateFrequencyResponse1e5Samples200FrequenciesM30(benchmark::State& state) {
  constexpr std::size_t kSamples = 100'000;
  constexpr double kTs = 0.001;
  // A deterministic broadband input (a 31-bit LFSR) through y[k] = 0.9 y[k-1] + 0.1 u[k-1].
  std::vector<double> u(kSamples), y(kSamples, 0.0);
  std::uint32_t lfsr = 0x1234567u;
  for (double& v : u) {
    lfsr = (lfsr >> 1) ^ (-(lfsr & 1u) & 0x48000000u);
    v = (lfsr & 1u) != 0 ? 1.0 : -1.0;
  }
  for (std::size_t k = 1; k < kSamples; ++k) y[k] = 0.9 * y[k - 1] + 0.1 * u[k - 1];
  // 200 frequencies from 10^-3 to 1 times Nyquist, logarithmically spaced.
  const double nyquist = std::numbers::pi / kTs;
  std::vector<double> w(200);
  for (std::size_t i = 0; i < w.size(); ++i) {
    w[i] = nyquist * std::pow(10.0, -3.0 + 3.0 * static_cast<double>(i) / 199.0);
  }
  w.back() = nyquist;
  identune::ident::SpectralOptions options;
  options.lag_window = 30;
  for (auto _ : state) {
    auto g = identune::ident::EstimateFrequencyResponse(u, y, kTs, w, options);
    benchmark::DoNotOptimize(g.response.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(kSamples));
}
BENCHMARK(BM_EstimateFrequencyResponse1e5Samples200FrequenciesM30)->Unit(benchmark::kMillisecond);

}  // namespace
