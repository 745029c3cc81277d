// Open-loop simulation speed: 10^6 samples of a third-order plant with a fractional
// deadtime (the inner loop of every identification and tuning run).
#include <benchmark/benchmark.h>

#include <vector>

#include "identune/analysis/discretization.h"
#include "identune/analysis/simulation.h"

namespace {

using identune::analysis::SampledPlant;
using identune::analysis::TransferFunction;

void BM_Simulate1e6SamplesThirdOrderFractionalDelay(benchmark::State& state) {
  // (s+10)(s+20)(s+30) with theta = 23.7 samples of 1 ms.
  const SampledPlant plant(TransferFunction({6000}, {1, 60, 1100, 6000}, 0.0237), 0.001);
  std::vector<double> u(1'000'000), y(u.size());
  for (std::size_t k = 0; k < u.size(); ++k) u[k] = (k / 200) % 2 == 0 ? 1.0 : -1.0;
  for (auto _ : state) {
    identune::analysis::Simulate(plant, u, y);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(u.size()));
}
BENCHMARK(BM_Simulate1e6SamplesThirdOrderFractionalDelay)->Unit(benchmark::kMillisecond);

void BM_DiscretiseThirdOrderWithFractionalDelay(benchmark::State& state) {
  const TransferFunction g({6000}, {1, 60, 1100, 6000}, 0.0237);
  for (auto _ : state) {
    SampledPlant plant(g, 0.001);
    benchmark::DoNotOptimize(plant);
  }
}
BENCHMARK(BM_DiscretiseThirdOrderWithFractionalDelay)->Unit(benchmark::kMicrosecond);

}  // namespace
