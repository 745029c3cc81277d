// Loop analysis speed: margins, peaks and the Nyquist verdict of the paper's loop (its
// Table 3 refined PID on the Eq. 19 plant, exact deadtime). The tuner calls this for every
// candidate controller.
#include <benchmark/benchmark.h>

#include "identune/analysis/loop_analysis.h"
#include "identune/design/refined_pid.h"

namespace {

void BM_AnalyzePaperLoop(benchmark::State& state) {
  const identune::analysis::TransferFunction plant({1778}, {1, 81.15, 1813}, 0.0188);
  const identune::design::PidGains gains(1.5396, 0.5203, 0.01808, 1.6685, 10.0);
  const auto loop = identune::analysis::Series(gains.Feedback(), plant);
  for (auto _ : state) {
    const auto analysis = identune::analysis::AnalyzeLoop(loop);
    benchmark::DoNotOptimize(analysis.peaks.Ms);
  }
}
BENCHMARK(BM_AnalyzePaperLoop)->Unit(benchmark::kMicrosecond);

}  // namespace
