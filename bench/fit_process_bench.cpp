// The whole `identune fit` process with default settings (the deadtime searched over
// [0, 20 %] of the record), as a user runs it: the paper's plant at 1 ms, multi-level steps,
// noise 0.02, written to a CSV file once per size; each iteration is one child process,
// reading the CSV, fitting and comparing the three orders, writing models.json. Issue 16's
// targets: 10^5 samples within 0.3 s, 10^6 within 2.5 s, 10^7 within 25 s and 1 GB of peak
// memory (the counter peak_rss_MB), and the 10^7 time within 11 times the 10^6 time.
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "child_benchmark.h"
#include "paper_recording.h"

namespace {

using namespace identune;

// The recording of `samples` samples (steps, or a PRBS), written once into the benchmark's
// temporary folder.
std::filesystem::path PaperCsv(std::size_t samples, bool prbs = false) {
  static std::map<std::pair<std::size_t, bool>, std::filesystem::path> written;
  if (auto it = written.find({samples, prbs}); it != written.end()) return it->second;
  const std::filesystem::path folder = std::filesystem::temp_directory_path() / "identune_bench";
  std::filesystem::create_directories(folder);
  const std::filesystem::path path =
      folder / fmt::format("paper_{}{}.csv", prbs ? "prbs_" : "", samples);
  bench::WritePaperRecording(path, samples, 1.0, 1, prbs);
  written[{samples, prbs}] = path;
  return path;
}

void FitProcess(benchmark::State& state, bool prbs) {
  const std::filesystem::path csv = PaperCsv(static_cast<std::size_t>(state.range(0)), prbs);
  const std::filesystem::path out =
      csv.parent_path() / fmt::format("models_{}{}.json", prbs ? "prbs_" : "", state.range(0));
  const std::vector<std::string> argv = {IDENTUNE_EXECUTABLE, "fit",    csv.string(), "--out",
                                         out.string(),        "--force"};
  double peak = 0.0;
  bench::TimeChildRuns(state, argv, [&](const bench::ChildRun& run) {
    peak = std::max(peak, static_cast<double>(run.peak_rss_bytes) / (1 << 20));
  });
  state.counters["peak_rss_MB"] = peak;
}

void BM_IdentuneFitProcess(benchmark::State& state) { FitProcess(state, false); }
// Issue 25: the same with a PRBS input (10 ms bits): auto screens the other families out
// as cheaply as on steps.
void BM_IdentuneFitProcessPrbs(benchmark::State& state) { FitProcess(state, true); }

BENCHMARK(BM_IdentuneFitProcessPrbs)
    ->Arg(100'000)
    ->Arg(1'000'000)
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime()
    ->Iterations(1);
BENCHMARK(BM_IdentuneFitProcess)
    ->Arg(100'000)
    ->Arg(1'000'000)
    ->Arg(10'000'000)
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime()
    ->Iterations(1);

}  // namespace
