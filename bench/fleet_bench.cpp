// identune.fleet.fit_many against `identune batch --jobs 2` on the batch benchmarks' fleet
// (fleet_recordings.h: 200 recordings of 10^4 samples), default fit settings, each run as
// one child process: batch writes every DIR/ID/models.json and the summary; fit_many runs
// in a /usr/bin/python3 child (PYTHONPATH: the built package) on a LocalCluster of 2 worker
// processes (one thread each) and returns the table. The batch runs right before each
// fit_many, under the same load. Counters: recordings_per_s of the fit_many process,
// call_recordings_per_s of the fit_many call alone (the cluster already started, as on a
// running cluster), batch_jobs2_recordings_per_s, startup_s (the interpreter, the imports,
// the cluster's start and shutdown) and dask_overhead_ms_per_recording (the call's time per
// recording over batch's).
#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "child_process.h"
#include "fleet_recordings.h"

namespace {

namespace fs = std::filesystem;
using identune::bench::Fleet;
constexpr int kRecordings = identune::bench::kFleetRecordings;

// The child: fit_many on a LocalCluster of 2 workers; writes the call's seconds to argv[2].
constexpr const char* kFitManyScript = R"(
import sys, time
from distributed import Client
from identune.fleet import fit_many, local_cluster
with local_cluster(2) as cluster, Client(cluster) as client:
    start = time.perf_counter()
    table = fit_many(sys.argv[1], client=client)
    seconds = time.perf_counter() - start
if len(table) != 200 or not (table["status"] == "ok").all():
    sys.exit(f"fit_many: {len(table)} rows, {(table['status'] != 'ok').sum()} not ok")
open(sys.argv[2], "w").write(repr(seconds))
)";

void BM_FleetFitManyLocalCluster2(benchmark::State& state) {
  setenv("PYTHONPATH", IDENTUNE_PYTHON_DIR, 1);
  const fs::path seconds_file = Fleet().parent_path() / "fit_many_seconds.txt";
  const std::vector<std::string> argv = {IDENTUNE_PYTHON_EXECUTABLE, "-c", kFitManyScript,
                                         Fleet().string(), seconds_file.string()};
  double wall = 0.0, call = 0.0, batch = 0.0;
  for (auto _ : state) {
    // The reference, right before, under the same load.
    const identune::bench::ChildRun batch_run =
        identune::bench::RunBatchOnFleet(2, Fleet().parent_path() / "fleet_batch_jobs2");
    if (batch_run.exit_code != 0) {
      state.SkipWithError(
          fmt::format("identune batch exited with {}", batch_run.exit_code).c_str());
      return;
    }
    batch = batch_run.wall_s;
    fs::remove(seconds_file);
    const identune::bench::ChildRun run = identune::bench::RunChild(argv);
    if (run.exit_code != 0) {
      state.SkipWithError(
          fmt::format("the fit_many child exited with {} (is identune's Python package built, "
                      "and python3-distributed installed?)",
                      run.exit_code)
              .c_str());
      return;
    }
    state.SetIterationTime(run.wall_s);
    wall = run.wall_s;
    std::ifstream(seconds_file) >> call;
  }
  state.counters["recordings_per_s"] = kRecordings / wall;
  state.counters["call_recordings_per_s"] = kRecordings / call;
  state.counters["startup_s"] = wall - call;
  state.counters["batch_jobs2_recordings_per_s"] = kRecordings / batch;
  state.counters["dask_overhead_ms_per_recording"] = (call - batch) / kRecordings * 1e3;
}
BENCHMARK(BM_FleetFitManyLocalCluster2)->Unit(benchmark::kSecond)->UseManualTime()->Iterations(1);

}  // namespace
