// The Python call overhead (issue 17: "a few milliseconds"): identune.fit and identune.tune
// called from Python in an embedded interpreter, against the very C++ functions the
// binding calls (python/src/bind_core.cpp: Fit, TuneFit), on the paper's recording
// (datasets/paper-servo/data.csv, 10^4 samples at 1 ms), and the whole `identune fit`
// process for comparison.
//
// Python minus Library is what the binding adds: the arguments formatted and parsed by
// CLI11, the copy of the recording's IoData into the fit, the result objects, the GIL.
// Each reports its wall time and the CPU time of the whole process (every thread: the fit
// and the GA run on all cores): on a loaded machine the wall times scatter by tens of ms,
// the CPU times by about one, and the binding's own work is single-threaded CPU work.
// Both sides compute the same thing: the setup checks that the library's models.json and
// gains.json are byte for byte the package's to_json(), and skips with an error otherwise.
//
// The interpreter is started once, at first use, and never finalised (the extension
// module's static objects may outlive a finalised interpreter); it finds the package in
// the build folder and NumPy where the configured Python has it (IDENTUNE_PYTHON_PATH, a
// list separated by ':', put in front of sys.path).
#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <pybind11/embed.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "child_benchmark.h"
#include "commands/commands.h"
#include "identune/ident/recording_reader.h"
#include "identune/workflow/analyze.h"
#include "identune/workflow/export.h"
#include "identune/workflow/fit.h"
#include "identune/workflow/gains_json.h"
#include "identune/workflow/models_file.h"
#include "identune/workflow/tune.h"

namespace {

namespace py = pybind11;
using namespace identune;

const char* const kPaperCsv = IDENTUNE_PAPER_CSV;

// The fastest repetition (--benchmark_repetitions=N): other load on the machine only ever
// adds time, so the minimum is the estimate least disturbed by it.
double Min(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

// The in-process benchmarks: wall time, and the CPU time of every thread of the process.
void InProcess(benchmark::internal::Benchmark* b) {
  b->Unit(benchmark::kMillisecond)
      ->MeasureProcessCPUTime()
      ->UseRealTime()
      ->ComputeStatistics("min", Min);
}

// The interpreter, with `paper` (the recording, read once), `fit()` and `tune(model)` as
// the benchmark loops call them, in the namespace this returns.
py::dict& Python() {
  static py::dict* globals = [] {
    py::initialize_interpreter();
    auto* g = new py::dict(py::module_::import("__main__").attr("__dict__"));
    (*g)["csv"] = kPaperCsv;
    (*g)["path"] = IDENTUNE_PYTHON_PATH;
    py::exec(R"(
import sys
sys.path[:0] = path.split(":")
import identune
paper = identune.read(csv)
def fit():
    return identune.fit(paper)
def tune(model):
    return identune.tune(model)
)",
             *g);
    return g;
  }();
  return *globals;
}

// The library side: the recording read by the reader the package uses, the fit as the
// binding's Fit makes it with the defaults of `identune fit`.
struct LibraryFit {
  std::vector<ident::IoData> data;
  std::vector<std::string> files{kPaperCsv};
  workflow::FitSettings settings;
  ident::ComparisonOptions options = cli::ComparisonOptionsOf(settings, false, "fit");

  LibraryFit() { data.push_back(ident::ReadRecording(kPaperCsv)); }

  workflow::FitStep Step() const {
    return workflow::FitRecordings(data, {}, files, options, settings.structures,
                                   settings.frf_segment);
  }
  std::string ModelsJson(const workflow::FitStep& step) const {
    return workflow::FormatModelsFile(workflow::ModelsContent(step, data, files));
  }
};

// `identune tune` on the fit's selected model, as the binding's TuneFit (population 100,
// 200 generations, Ms <= 1.4, the recording's Ts), gains.json included.
std::string LibraryTune(const LibraryFit& fit, const workflow::FitStep& step) {
  workflow::TuningSettings settings;
  const workflow::PlantSet plants =
      workflow::PlantsOf(step.comparison, step.comparison.selected_index, "models.json");
  const workflow::TuneStep tuned =
      workflow::Tune(plants, workflow::ResolveTuning(settings, fit.data.front().Ts()), settings);
  if (!tuned.result.IsSolutionUsable()) throw std::runtime_error(tuned.result.message);
  return workflow::FormatGainsFile(tuned);
}

// Whether the package returns what the library computes (the benchmarks' premise).
bool SameAsPackage(benchmark::State& state) {
  static const std::string verdict = [] {
    const LibraryFit library;
    const workflow::FitStep step = library.Step();
    py::dict& g = Python();
    const py::object fit = g["fit"]();
    if (library.ModelsJson(step) != fit.attr("to_json")().cast<std::string>()) {
      return std::string("models.json differs from identune.fit(...).to_json()");
    }
    const py::object tuned = g["tune"](fit.attr("selected"));
    if (LibraryTune(library, step) != tuned.attr("to_json")().cast<std::string>()) {
      return std::string("gains.json differs from identune.tune(...).to_json()");
    }
    return std::string();
  }();
  if (!verdict.empty()) state.SkipWithError(verdict.c_str());
  return verdict.empty();
}

void BM_PythonFit(benchmark::State& state) {
  if (!SameAsPackage(state)) return;
  const py::object fit = Python()["fit"];
  for (auto _ : state) {
    const py::object result = fit();
    benchmark::DoNotOptimize(result.ptr());
  }
}
BENCHMARK(BM_PythonFit)->Apply(InProcess);

void BM_LibraryFit(benchmark::State& state) {
  if (!SameAsPackage(state)) return;
  const LibraryFit library;
  for (auto _ : state) {
    const workflow::FitStep step = library.Step();
    benchmark::DoNotOptimize(library.ModelsJson(step).size());
  }
}
BENCHMARK(BM_LibraryFit)->Apply(InProcess);

void BM_PythonTune(benchmark::State& state) {
  if (!SameAsPackage(state)) return;
  py::dict& g = Python();
  const py::object model = g["fit"]().attr("selected");
  const py::object tune = g["tune"];
  for (auto _ : state) {
    const py::object result = tune(model);
    benchmark::DoNotOptimize(result.ptr());
  }
}
BENCHMARK(BM_PythonTune)->Apply(InProcess);

void BM_LibraryTune(benchmark::State& state) {
  if (!SameAsPackage(state)) return;
  const LibraryFit library;
  const workflow::FitStep step = library.Step();
  for (auto _ : state) benchmark::DoNotOptimize(LibraryTune(library, step).size());
}
BENCHMARK(BM_LibraryTune)->Apply(InProcess);

// `identune fit datasets/paper-servo/data.csv --out models.json`: the process as a shell
// runs it (start-up, reading, the fit, writing); cpu_ms: the child's user + system time.
void BM_FitPaperCli(benchmark::State& state) {
  const std::filesystem::path folder = std::filesystem::temp_directory_path() / "identune_bench";
  std::filesystem::create_directories(folder);
  const std::string out = (folder / "python_bench_models.json").string();
  const std::vector<std::string> argv = {
      IDENTUNE_EXECUTABLE, "fit", kPaperCsv, "--out", out, "--force"};
  double cpu_s = 0.0;
  bench::TimeChildRuns(state, argv, [&](const bench::ChildRun& run) { cpu_s += run.cpu_s; });
  state.counters["cpu_ms"] = benchmark::Counter(1e3 * cpu_s, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_FitPaperCli)
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime()
    ->ComputeStatistics("min", Min);

}  // namespace
