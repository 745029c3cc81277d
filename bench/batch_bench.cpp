// `identune batch` over a fleet: 200 recordings of 10^4 samples each (the paper's plant at
// 1 ms, its gain varied by up to +-5 %, each with its own steps and noise), generated once
// into a temporary folder, fitted with default settings as one child process per run at
// --jobs 1 and --jobs 2 (issue 16: the parallel efficiency should be close to 2 on the
// 2-core machine). Counters: recordings_per_s; with --jobs 2 speedup (against --jobs 1 in
// the same process); per_recording_ms against single_fit_ms, one `identune fit` process of
// one such recording, and their difference overhead_ms (negative: batch saves the process
// start-up and more per recording than it adds); cpu_per_recording_ms and cores_used (CPU
// time over wall time), and with --jobs 2 cpu_efficiency_x2, the speedup two idle cores
// would give.
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "child_benchmark.h"
#include "fleet_recordings.h"

namespace {

namespace fs = std::filesystem;
using identune::bench::Fleet;
constexpr int kRecordings = identune::bench::kFleetRecordings;

// Wall time of one `identune fit` of the fleet's first recording (default threads).
double SingleFitSeconds() {
  static const double seconds = [] {
    const fs::path out = Fleet().parent_path() / "single_models.json";
    double best = 1e300;
    for (int i = 0; i < 5; ++i) {
      const auto run = identune::bench::RunChild({IDENTUNE_EXECUTABLE, "fit",
                                                  (Fleet() / "drive-000.csv").string(), "--out",
                                                  out.string(), "--force"});
      if (run.exit_code != 0) return -1.0;
      best = std::min(best, run.wall_s);
    }
    return best;
  }();
  return seconds;
}

void BM_IdentuneBatchProcess(benchmark::State& state) {
  static double jobs1_rate = 0.0, jobs1_cpu = 0.0;
  const int jobs = static_cast<int>(state.range(0));
  const fs::path out = Fleet().parent_path() / fmt::format("batch_jobs{}", jobs);
  const std::vector<std::string> argv = identune::bench::BatchOnFleetArgv(jobs, out);
  double rate = 0.0, wall = 0.0, cpu = 0.0;
  const bool ran = identune::bench::TimeChildRuns(state, argv, [&](const auto& run) {
    wall = run.wall_s;
    cpu = run.cpu_s;
    rate = kRecordings / run.wall_s;
    state.counters["peak_rss_MB"] = static_cast<double>(run.peak_rss_bytes) / (1 << 20);
  });
  if (!ran) return;
  state.counters["recordings_per_s"] = rate;
  state.counters["cpu_per_recording_ms"] = cpu / kRecordings * 1e3;
  state.counters["cores_used"] = cpu / wall;
  if (jobs == 1) {
    jobs1_rate = rate;
    jobs1_cpu = cpu;
    const double single = SingleFitSeconds();
    state.counters["single_fit_ms"] = single * 1e3;
    state.counters["per_recording_ms"] = wall / kRecordings * 1e3;
    state.counters["overhead_ms"] = (wall / kRecordings - single) * 1e3;
  } else if (jobs1_rate > 0.0) {
    state.counters["speedup"] = rate / jobs1_rate;
    // What the speedup would be with two idle cores: the CPU each recording costs at
    // --jobs 1 against --jobs 2 (contention shows as more CPU per recording), times 2. On a
    // shared machine the wall-clock speedup also pays for the other processes' load.
    state.counters["cpu_efficiency_x2"] = 2.0 * jobs1_cpu / cpu;
  }
}
BENCHMARK(BM_IdentuneBatchProcess)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kSecond)
    ->UseManualTime()
    ->Iterations(1);

}  // namespace
