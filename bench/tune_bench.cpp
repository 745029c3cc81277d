// The tuner at the paper's settings (Table 2: population 100, 200 generations; 2 s horizon
// at 1 ms, Ms <= 1.4 checked on every candidate), on the paper's plant (Eq. 19). Target:
// at most 0.2 s wall on the 2-core reference machine (issue 5). With a second-order
// measurement filter tuned and Mt, Mks limited: at most twice the paper's tuning; a
// ten-point trade-off sweep: under 3 s (issue 27). N tuned under an Mks limit, for
// comparison.
#include <benchmark/benchmark.h>

#include "identune/design/loop_screen.h"
#include "identune/design/pid_tuner.h"
#include "identune/design/tracking_cost.h"
#include "identune/design/tradeoff.h"

namespace {

using identune::analysis::TransferFunction;
const TransferFunction kPaper({1778}, {1, 81.15, 1813}, 0.0188);

// One tuning of the paper's plant per iteration, with the GA's evaluation count.
void TunePaperPlant(benchmark::State& state, const identune::design::TuningOptions& options) {
  std::size_t evaluations = 0;
  for (auto _ : state) {
    const auto r = identune::design::TunePid({&kPaper, 1}, options);
    evaluations = r.ga.evaluations;
    benchmark::DoNotOptimize(r.objective);
  }
  state.counters["evaluations"] = static_cast<double>(evaluations);
}

void BM_TunePaperSettings(benchmark::State& state) {
  identune::design::TuningOptions options;
  options.ga.threads = static_cast<int>(state.range(0));
  TunePaperPlant(state, options);
}
BENCHMARK(BM_TunePaperSettings)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The setting: --filter 2 --mt 1.3 --mks 5 (Tf tuned; Mks of the paper's default
// tuning is Kp (1 + N) = 9.4, so 5 binds).
identune::design::TuningOptions FilteredOptions(int threads) {
  identune::design::TuningOptions options;
  options.ga.threads = threads;
  options.filter_order = 2;
  options.mt_limit = 1.3;
  options.mks_limit = 5.0;
  return options;
}

void BM_TuneFilterMtMks(benchmark::State& state) {
  TunePaperPlant(state, FilteredOptions(static_cast<int>(state.range(0))));
}
BENCHMARK(BM_TuneFilterMtMks)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// N tuned (--N tune: Td/N in (Ts, Tu)) under Mks <= 6, reference problem C6: its screen's
// grid reaches kp_max (1 + td_max/Ts), past every N the box allows.
void BM_TuneNMks(benchmark::State& state) {
  identune::design::TuningOptions options;
  options.ga.threads = static_cast<int>(state.range(0));
  options.tune_N = true;
  options.mks_limit = 6.0;
  TunePaperPlant(state, options);
}
BENCHMARK(BM_TuneNMks)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Ten tunings along the front: Ms from 1.1 to 2.6 at the paper's settings; Mks from 1.25
// to 20 with the filter of BM_TuneFilterMtMks.
void BM_TradeoffSweep(benchmark::State& state) {
  using identune::design::TradeoffLimit;
  const bool mks = state.range(0) == 1;
  identune::design::TuningOptions options =
      mks ? FilteredOptions(2) : identune::design::TuningOptions{};
  options.ga.threads = 2;
  const TradeoffLimit limit = mks ? TradeoffLimit::kMks : TradeoffLimit::kMs;
  const std::vector<double> limits = identune::design::TradeoffLimits(limit, mks ? 5.0 : 1.4, 10);
  int feasible = 0;
  for (auto _ : state) {
    const auto front = identune::design::SweepTradeoff({&kPaper, 1}, options, limit, limits);
    feasible = 0;
    for (const auto& p : front.points) feasible += p.feasible ? 1 : 0;
    benchmark::DoNotOptimize(front.points.data());
  }
  state.counters["feasible"] = feasible;
}
BENCHMARK(BM_TradeoffSweep)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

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

void BM_LoopScreenFilterPeaks(benchmark::State& state) {
  identune::design::LoopScreen::Form form;
  form.filter_order = 2;
  form.tf_min = 0.001;
  form.mt = true;
  form.mks = true;
  const identune::design::LoopScreen screen(kPaper, identune::design::LoopScreen::Loop::kContinuous,
                                            {3.09, 0.1, 0.1}, form, 0.001);
  for (auto _ : state) benchmark::DoNotOptimize(screen.Check(0.86, 0.04, 0.014, 0.002));
  state.counters["grid_points"] = static_cast<double>(screen.grid_points());
}
BENCHMARK(BM_LoopScreenFilterPeaks)->Unit(benchmark::kMicrosecond);

}  // namespace
