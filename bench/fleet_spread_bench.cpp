// Issue 25: one drive must not stall a fleet. `identune fit` with the defaults on each of 40
// realistic fleet drives (tests/support/realistic_recording.h: random first- and
// second-order drives, 10^4 samples at 1 ms of 0.2 s steps, quantised, coloured noise; the
// kind of drive whose P3D fit once ran for minutes), one child process each, as `batch`
// runs each recording on one thread. Counters: the median and the largest wall time per
// recording, and their ratio max_over_median (the target: at most 5).
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "child_process.h"
#include "realistic_recording.h"

namespace {

namespace fs = std::filesystem;
constexpr int kDrives = 40;

std::vector<fs::path> Drives() {
  static const std::vector<fs::path> files = [] {
    const fs::path folder = fs::temp_directory_path() / "identune_bench" / "realistic_fleet";
    fs::create_directories(folder);
    std::vector<fs::path> written;
    for (int i = 1; i <= kDrives; ++i) {
      const fs::path path = folder / fmt::format("drive-{:02}.csv", i);
      identune::testing::WriteCsv(identune::testing::FleetDrive(static_cast<std::uint64_t>(i)),
                                  path.string());
      written.push_back(path);
    }
    return written;
  }();
  return files;
}

void BM_RealisticFleetPerRecording(benchmark::State& state) {
  std::vector<double> seconds;
  for (auto _ : state) {
    seconds.clear();
    double total = 0.0;
    for (const fs::path& csv : Drives()) {
      const identune::bench::ChildRun run = identune::bench::RunChild(
          {IDENTUNE_EXECUTABLE, "fit", csv.string(), "--out",
           (csv.parent_path() / (csv.stem().string() + ".json")).string(), "--force"});
      if (run.exit_code != 0) {
        state.SkipWithError(("identune fit " + csv.string() + " failed").c_str());
        return;
      }
      seconds.push_back(run.wall_s);
      total += run.wall_s;
    }
    state.SetIterationTime(total);
  }
  std::sort(seconds.begin(), seconds.end());
  const double median = seconds[seconds.size() / 2];
  state.counters["median_ms"] = median * 1e3;
  state.counters["max_ms"] = seconds.back() * 1e3;
  state.counters["max_over_median"] = seconds.back() / median;
}
BENCHMARK(BM_RealisticFleetPerRecording)
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime()
    ->Iterations(1);

}  // namespace
