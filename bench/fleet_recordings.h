// The fleet of the batch benchmarks (batch_bench.cpp, fleet_bench.cpp): 200 recordings of
// 10^4 samples each, the paper's plant at 1 ms (paper_recording.h) with its gain varied by
// up to +-5 %, each with its own steps and noise, generated once per process into a
// temporary folder as drive-000.csv ... drive-199.csv.
#pragma once

#include <fmt/format.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "child_process.h"
#include "paper_recording.h"

namespace identune::bench {

inline constexpr int kFleetRecordings = 200;
inline constexpr std::size_t kFleetSamples = 10'000;

/// The fleet's folder (written on the first call).
inline std::filesystem::path Fleet() {
  static const std::filesystem::path folder = [] {
    const std::filesystem::path f =
        std::filesystem::temp_directory_path() / "identune_bench" / "fleet";
    std::filesystem::remove_all(f);
    std::filesystem::create_directories(f);
    for (int i = 0; i < kFleetRecordings; ++i) {
      const double gain = 1.0 + 0.05 * (static_cast<double>(i % 21) - 10.0) / 10.0;
      WritePaperRecording(f / fmt::format("drive-{:03}.csv", i), kFleetSamples, gain,
                          static_cast<std::uint64_t>(i) + 1);
    }
    return f;
  }();
  return folder;
}

/// `identune batch FLEET --out OUT --force --jobs JOBS` (IDENTUNE_EXECUTABLE: the
/// executable, bench/CMakeLists.txt).
inline std::vector<std::string> BatchOnFleetArgv(int jobs, const std::filesystem::path& out) {
  return {IDENTUNE_EXECUTABLE, "batch", Fleet().string(), "--out", out.string(),
          "--force",           "--jobs", std::to_string(jobs)};
}

/// That command as a child process.
inline ChildRun RunBatchOnFleet(int jobs, const std::filesystem::path& out) {
  return RunChild(BatchOnFleetArgv(jobs, out));
}

}  // namespace identune::bench
