// identune_realistic_recordings OUTDIR [SEED]: writes every scenario of
// realistic_recording.h as OUTDIR/NAME.csv (time,u,y) and OUTDIR/NAME.json (name, Ts,
// family, dead_zone, c_lo, c_hi, truth, truth_names), so that the Python tests use the
// same recordings as the C++ ones. SEED defaults to 1. Exit codes: 0, 1 usage, 2 I/O.
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "realistic_recording.h"

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: identune_realistic_recordings OUTDIR [SEED]\n");
    return 1;
  }
  std::uint64_t seed = 1;
  if (argc == 3) {
    const std::string text = argv[2];
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), seed);
    if (text.empty() || error != std::errc{} || end != text.data() + text.size()) {
      std::fprintf(stderr, "SEED '%s' is not a non-negative integer\n", argv[2]);
      return 1;
    }
  }
  try {
    const std::filesystem::path out(argv[1]);
    std::filesystem::create_directories(out);
    for (const auto& r : identune::testing::AllScenarios(seed)) {
      identune::testing::WriteCsv(r, (out / (r.name + ".csv")).string());
      const nlohmann::json meta = {{"name", r.name},       {"Ts", r.Ts},
                                   {"family", r.family},   {"dead_zone", r.dead_zone},
                                   {"c_lo", r.c_lo},       {"c_hi", r.c_hi},
                                   {"truth", r.truth},     {"truth_names", r.truth_names},
                                   {"samples", r.u.size()}};
      std::ofstream json(out / (r.name + ".json"));
      json << meta.dump(2) << '\n';
      if (!json) throw std::runtime_error((out / (r.name + ".json")).string() + ": write failed");
    }
  } catch (const std::exception& error) {
    std::fprintf(stderr, "%s\n", error.what());
    return 2;
  }
  return 0;
}
