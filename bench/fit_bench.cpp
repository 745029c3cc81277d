// Identification speed: all three orders fitted and compared (identune fit's work) on the
// paper's plant sampled at 1 ms with noise, 10^5 and 10^6 samples; and one fit of each zero
// and integrating structure (BM_FitStructure, labelled by its code) on 10^5 samples.
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <cstdint>
#include <optional>
#include <vector>

#include "identune/analysis/discretization.h"
#include "identune/analysis/simulation.h"
#include "identune/ident/excitation.h"
#include "identune/analysis/process_structure.h"
#include "identune/ident/model_comparison.h"
#include "identune/ident/process_fit.h"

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

namespace {

// One fit of each zero and integrating structure on 10^5 samples of a plant of that
// structure (voltage to position for the integrators, with an input offset), seeded noise;
// then P1D and P2D behind a dead zone, on steps over [-5, 5].
struct StructureCase {
  const char* code;
  analysis::TransferFunction plant;
  double input_offset;
  double low, high;  // input levels
  std::optional<analysis::DeadZone> zone{};            // in front of the plant
  ident::DeadZoneFit form = ident::DeadZoneFit::kNone;  // and fitted so
  const char* label = code;
};

const StructureCase kCases[] = {
    {"P1DZ", analysis::TransferFunction({6.0, 20.0}, {1.0, 10.0}, 0.0135), 0.0, 0.0, 5.0},
    {"P2DZ", analysis::TransferFunction({80.0, 400.0}, {1.0, 50.0, 400.0}, 0.0105), 0.0, 0.0, 5.0},
    {"P3DZ",
     analysis::TransferFunction({200.0, 2000.0}, {1.0, 55.0, 650.0, 2000.0}, 0.01), 0.0, 0.0,
     5.0},
    {"P0DI", analysis::TransferFunction({1.5}, {1.0, 0.0}, 0.02), -0.4, -3.0, 2.0},
    {"P1DI", analysis::TransferFunction({16.0}, {1.0, 20.0, 0.0}, 0.0125), 2.3, 0.0, 5.0},
    {"P2DI", analysis::TransferFunction({600.0}, {1.0, 80.0, 1200.0, 0.0}, 0.01), 1.7, 0.0, 5.0},
    // Behind a dead zone (the fit includes the linear fit it starts from).
    {"P1D", analysis::TransferFunction({20.0}, {1.0, 10.0}, 0.0135), 0.0, -5.0, 5.0,
     analysis::DeadZone{-1.2, 1.2}, ident::DeadZoneFit::kSymmetric, "P1D+DZ symmetric"},
    {"P1D", analysis::TransferFunction({20.0}, {1.0, 10.0}, 0.0135), 0.0, -5.0, 5.0,
     analysis::DeadZone{-1.0, 1.5}, ident::DeadZoneFit::kAsymmetric, "P1D+DZ asymmetric"},
    {"P2D", analysis::TransferFunction({400.0}, {1.0, 50.0, 400.0}, 0.0105), 0.0, -5.0, 5.0,
     analysis::DeadZone{-1.0, 1.5}, ident::DeadZoneFit::kAsymmetric, "P2D+DZ asymmetric"},
};

void BM_FitStructure(benchmark::State& state) {
  const StructureCase& c = kCases[state.range(0)];
  constexpr std::size_t kSamples = 100'000;
  ident::ExcitationOptions excitation;
  excitation.Ts = 0.001;
  excitation.duration_s = static_cast<double>(kSamples - 1) * excitation.Ts;
  excitation.low = c.low;
  excitation.high = c.high;
  std::vector<double> u = ident::MultiLevelSteps(excitation);
  const analysis::InputMap map{c.input_offset, c.zone};
  std::vector<double> v = u;
  for (double& x : v) x = map(x);
  std::vector<double> y = analysis::Simulate(analysis::SampledPlant(c.plant, excitation.Ts), v);
  ident::AddGaussianNoise(y, 0.002, 1);
  const ident::IoData data = ident::IoData::FromSamples(u, y, excitation.Ts);
  ident::ProcessFitOptions options;
  options.structure = *analysis::ProcessStructure::Parse(c.code);
  options.max_delay_s = 0.2;
  options.deadzone = c.form;
  state.SetLabel(c.label);
  for (auto _ : state) {
    const ident::ProcessFit fit = ident::FitProcessModel({data}, options);
    benchmark::DoNotOptimize(fit.sum_squared_residuals);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kSamples));
}
BENCHMARK(BM_FitStructure)->DenseRange(0, 8)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
