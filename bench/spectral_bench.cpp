// Empirical frequency response speed: Welch's estimate with the resolution rule, as
// `identune fit` computes it once over its recordings (the response length of the paper's
// plant, 120 log-spaced bins kept), on 10^5 and 10^6 samples of the paper's plant.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "identune/analysis/discretization.h"
#include "identune/analysis/simulation.h"
#include "identune/ident/excitation.h"
#include "identune/ident/spectral_analysis.h"

namespace {

void BM_EstimateFrequencyResponsePaperPlant(benchmark::State& state) {
  const auto samples = static_cast<std::size_t>(state.range(0));
  identune::ident::ExcitationOptions excitation;
  excitation.Ts = 0.001;
  excitation.duration_s = static_cast<double>(samples - 1) * excitation.Ts;
  excitation.hold_s = 0.02;
  const std::vector<double> u = identune::ident::Prbs(excitation);
  const identune::analysis::TransferFunction g({1778.0}, {1.0, 81.15, 1813.0}, 0.0188);
  std::vector<double> y =
      identune::analysis::Simulate(identune::analysis::SampledPlant(g, 0.001), u);
  identune::ident::AddGaussianNoise(y, 0.02, 1);
  identune::ident::SpectralOptions options;
  options.response_length_s = identune::ident::ResponseLengthS(g);
  options.points = 120;
  for (auto _ : state) {
    auto estimate = identune::ident::EstimateFrequencyResponse(u, y, 0.001, options);
    benchmark::DoNotOptimize(estimate.response.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(samples));
}
BENCHMARK(BM_EstimateFrequencyResponsePaperPlant)
    ->Arg(100'000)
    ->Arg(1'000'000)
    ->Unit(benchmark::kMillisecond);

}  // namespace
