// The real hardware recordings of ../shared/datasets/real (beside the clone; their licences
// do not allow copying them into the project). CI has ../shared beside the clone: there
// (CI=true) a missing recording is a failure, elsewhere the test is skipped.
//
//   const std::string path = identune::testing::RealRecording("daisy-dryer");
//   if (path.empty()) IDENTUNE_MISSING_REAL_RECORDING("daisy-dryer");
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>

namespace identune::testing {

/// ../shared/datasets/real/NAME/data.csv beside the source tree, or "" when it is not there.
inline std::string RealRecording(const std::string& name) {
  const std::filesystem::path path = std::filesystem::path(IDENTUNE_SOURCE_DIR) / ".." / "shared" /
                                     "datasets" / "real" / name / "data.csv";
  return std::filesystem::is_regular_file(path) ? path.lexically_normal().string() : "";
}

/// Whether the tests run under CI (the environment variable CI is "true").
inline bool InCi() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string_view(ci) == "true";
}

}  // namespace identune::testing

/// In a test body: fails under CI, else skips, naming the recording.
#define IDENTUNE_MISSING_REAL_RECORDING(name)                                              \
  do {                                                                                     \
    if (::identune::testing::InCi()) {                                                     \
      FAIL() << "../shared/datasets/real/" << (name) << "/data.csv is missing under CI";   \
    }                                                                                      \
    GTEST_SKIP() << "../shared/datasets/real/" << (name) << "/data.csv is not beside the " \
                 << "clone";                                                               \
  } while (false)
