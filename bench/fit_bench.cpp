// Identification speed: all three orders fitted and compared (identune fit's work) on the
// paper's plant sampled at 1 ms with noise, 10^5 and 10^6 samples.
#include <benchmark/benchmark.h>
#include <malloc.h>

#include "identune/analysis/discretization.h"
#include "identune/analysis/simulation.h"
#include "identune/ident/excitation.h"
#include "identune/ident/model_comparison.h"

namespace {

using namespace identune;

// The allocator settings of the identune executable (cli/src/main.cpp), so that the
// benchmark measures what a user's `identune fit` does.
const bool kAllocatorTuned = [] {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  return true;
}();

ident::IoData PaperRecording(std::size_t samples) {
  ident::ExcitationOptions excitation;
  excitation.Ts = 0.001;
  excitation.duration_s = static_cast<double>(samples - 1) * excitation.Ts;
  const std::vector<double> u = ident::MultiLevelSteps(excitation);
  const analysis::SampledPlant plant(analysis::TransferFunction({1778}, {1, 81.15, 1813}, 0.0188),
                                     excitation.Ts);
  std::vector<double> y = analysis::Simulate(plant, u);
  ident::AddGaussianNoise(y, 0.02, 1);
  return ident::IoData::FromSamples(u, y, excitation.Ts);
}

void BM_FitAndCompareThreeOrders(benchmark::State& state) {
  const ident::IoData data = PaperRecording(static_cast<std::size_t>(state.range(0)));
  ident::ComparisonOptions options;
  // The default deadtime scan covers 20 % of the record; a drive's deadtime is a few ms,
  // and a user with 1000 s of data would bound it (--max-delay-s). Keep the scan at 0.2 s.
  options.fit.max_delay_s = 0.2;
  for (auto _ : state) {
    const ident::Comparison c = ident::FitAndCompare({data}, options);
    benchmark::DoNotOptimize(c.selected_index);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_FitAndCompareThreeOrders)
    ->Arg(100'000)
    ->Arg(1'000'000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
