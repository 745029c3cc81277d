// Input signals for identification experiments, and measurement noise to add to a
// simulated response. A recording is only as informative as its input: it must excite
// the plant at the frequencies the model has to be right at (around the intended
// closed-loop bandwidth) and, for a static gain and offsets, at several amplitudes.
//
//   ExcitationOptions options;                 // Ts 1 ms, 10 s, 0..5 V, 0.2 s holds
//   std::vector<double> u = MultiLevelSteps(options);
//
// Both generators are deterministic functions of their options (seed included), the same
// on every platform: identune draws its own random numbers rather than relying on the
// implementation-defined distributions of <random>.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace identune::ident {

struct ExcitationOptions {
  double Ts = 0.001;         ///< sample time [s], > 0
  double duration_s = 10.0;  ///< length [s]; the signal has round(duration/Ts) + 1 samples
  double low = 0.0;          ///< lowest level [input unit]
  double high = 5.0;         ///< highest level [input unit], > low
  double hold_s = 0.2;       ///< how long each level (or PRBS bit) is held [s], >= Ts
  std::uint64_t seed = 1;    ///< any value; the same seed gives the same signal

  /// False, with the reason in *why, when a field breaks its rule.
  bool IsValid(std::string* why) const;
  /// round(duration_s / Ts) + 1.
  std::size_t samples() const;
};

/// Multi-level random steps (an amplitude-modulated PRBS, "APRBS"): every hold_s a new
/// level drawn uniformly from [low, high]. Informative for gain, dynamics and
/// non-linearity in amplitude. @throws identune::InvalidInput if the options are invalid.
std::vector<double> MultiLevelSteps(const ExcitationOptions& options);

/// Maximum-length binary sequence (15-bit LFSR, x^15 + x^14 + 1, period 32767 bits)
/// between low and high with bit period hold_s; the seed picks the starting state.
/// Flat spectrum up to about 1/(2 hold_s) Hz. @throws identune::InvalidInput as above.
std::vector<double> Prbs(const ExcitationOptions& options);

/// Adds white Gaussian noise of standard deviation `sd` (>= 0) to `y`, seeded.
/// @throws identune::InvalidInput if sd is negative or not finite.
void AddGaussianNoise(std::span<double> y, double sd, std::uint64_t seed);

}  // namespace identune::ident
