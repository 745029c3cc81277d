// The paper's plant 1778/(s^2 + 81.15 s + 1813) e^(-0.0188 s) at 1 ms under multi-level
// steps with noise 0.02, written as a `time,u,y` CSV: the recording of the process
// benchmarks (fit_process_bench.cpp, batch_bench.cpp).
#pragma once

#include <fmt/format.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "identune/analysis/discretization.h"
#include "identune/analysis/simulation.h"
#include "identune/ident/excitation.h"

namespace identune::bench {

/// Writes `samples` samples of the plant, its gain scaled by `gain_scale`, the steps and
/// the noise drawn from `seed`, to `path`; with `prbs` the input is a PRBS of 10 ms bits
/// between 0 and 5 V instead of the multi-level steps.
inline void WritePaperRecording(const std::filesystem::path& path, std::size_t samples,
                                double gain_scale = 1.0, std::uint64_t seed = 1,
                                bool prbs = false) {
  ident::ExcitationOptions excitation;
  excitation.Ts = 0.001;
  excitation.duration_s = static_cast<double>(samples - 1) * excitation.Ts;
  excitation.seed = seed;
  if (prbs) excitation.hold_s = 0.01;
  const std::vector<double> u = prbs ? ident::Prbs(excitation) : ident::MultiLevelSteps(excitation);
  const analysis::SampledPlant plant(
      analysis::TransferFunction({1778 * gain_scale}, {1, 81.15, 1813}, 0.0188), excitation.Ts);
  std::vector<double> y = analysis::Simulate(plant, u);
  ident::AddGaussianNoise(y, 0.02, seed);
  std::FILE* file = std::fopen(path.c_str(), "w");
  if (file == nullptr) throw std::runtime_error("cannot write " + path.string());
  std::string chunk = "time,u,y\n";
  for (std::size_t k = 0; k < samples; ++k) {
    fmt::format_to(std::back_inserter(chunk), "{:.3f},{:.6g},{:.6g}\n",
                   static_cast<double>(k) * excitation.Ts, u[k], y[k]);
    if (chunk.size() > (1 << 20)) {
      std::fwrite(chunk.data(), 1, chunk.size(), file);
      chunk.clear();
    }
  }
  std::fwrite(chunk.data(), 1, chunk.size(), file);
  std::fclose(file);
}

}  // namespace identune::bench
