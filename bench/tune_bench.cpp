// The tuner at the paper's settings (Table 2: population 100, 200 generations; 2 s horizon
// at 1 ms, Ms <= 1.4 checked on every candidate), on the paper's plant (Eq. 19). Target:
// at most 0.2 s wall on the 2-core reference machine (issue 5).
#include <benchmark/benchmark.h>

#include "identune/design/loop_screen.h"
#include "identune/design/pid_tuner.h"
#include "identune/design/tracking_cost.h"

namespace {

using identune::analysis::TransferFunction;
const TransferFunction kPaper({1778}, {1, 81.15, 1813}, 0.0188);

void BM_TunePaperSettings(benchmark::State& state) {
  identune::design::TuningOptions options;
  options.ga.threads = static_cast<int>(state.range(0));
  std::size_t evaluations = 0;
  for (auto _ : state) {
    const auto r = identune::design::TunePid({&kPaper, 1}, options);
    evaluations = r.ga.evaluations;
    benchmark::DoNotOptimize(r.objective);
  }
  state.counters["evaluations"] = static_cast<double>(evaluations);
}
BENCHMARK(BM_TunePaperSettings)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// One candidate's parts: the 2 s ISE simulation and the Nyquist/Ms screen.
void BM_TrackingCost2s(benchmark::State& state) {
  const identune::design::TrackingCost cost(kPaper, 0.001, 2.0);
  const auto c =
      identune::design::Discretize(identune::design::PidGains(0.86, 0.04, 0.014, 1.0, 10.0), 0.001);
  for (auto _ : state) benchmark::DoNotOptimize(cost.Ise(c));
}
BENCHMARK(BM_TrackingCost2s)->Unit(benchmark::kMicrosecond);

void BM_LoopScreen(benchmark::State& state) {
  const identune::design::LoopScreen screen(kPaper, identune::design::LoopScreen::Loop::kContinuous,
                                            {3.09, 0.1, 0.1}, 10.0, 0.001);
  for (auto _ : state) benchmark::DoNotOptimize(screen.Check(0.86, 0.04, 0.014));
  state.counters["grid_points"] = static_cast<double>(screen.grid_points());
}
BENCHMARK(BM_LoopScreen)->Unit(benchmark::kMicrosecond);

}  // namespace
