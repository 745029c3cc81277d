// The loop of a process benchmark: each iteration one child process (child_process.h),
// timed by its wall time (the benchmark registered with UseManualTime).
#pragma once

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <string>
#include <vector>

#include "child_process.h"

namespace identune::bench {

/// Runs `argv` once per iteration of `state`, each run's wall time the iteration's time;
/// `on_run(const ChildRun&)` sees every run (for its counters). Returns false when a run
/// exits other than with 0: the benchmark is then skipped with an error naming the
/// command (argv[1]) and its exit status, and the remaining iterations are not run.
template <typename OnRun>
bool TimeChildRuns(benchmark::State& state, const std::vector<std::string>& argv, OnRun on_run) {
  for (auto _ : state) {
    const ChildRun run = RunChild(argv);
    if (run.exit_code != 0) {
      state.SkipWithError(
          fmt::format("identune {} exited with {}", argv.at(1), run.exit_code).c_str());
      return false;
    }
    state.SetIterationTime(run.wall_s);
    on_run(run);
  }
  return true;
}

}  // namespace identune::bench
