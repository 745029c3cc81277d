// Frequency response of a plant with the deadtime exact: G(j w) = num(j w)/den(j w)
// e^(-j w theta). No rational approximation of the delay is used anywhere.
//
//   const std::vector<double> w = LogSpace(0.1, 1000.0, 400);      // [rad/s]
//   const Bode bode = BodeResponse(g, w);
//   // bode.magnitude[i] = |G(j w_i)|, bode.phase_deg[i] continuous in w
//
// The phase is continuous along the grid: the rational part is unwrapped from sample to
// sample (so the grid must be fine enough that it turns by less than 180 degrees between
// neighbours; any LogSpace grid of a few hundred points is, for plants of order <= 3),
// and the delay's -w theta is added in closed form, so that part is exact however coarse
// the grid.
#pragma once

#include <complex>
#include <span>
#include <vector>

#include "identune/analysis/discretization.h"
#include "identune/analysis/transfer_function.h"

namespace identune::analysis {

/// G(j w_k) for each frequency w_k [rad/s] (any real values, in any order).
std::vector<std::complex<double>> FrequencyResponse(const TransferFunction& g,
                                                    std::span<const double> frequency_rad_per_s);

/// Magnitude and continuous phase along an increasing frequency grid.
struct Bode {
  std::vector<double> frequency_rad_per_s;
  std::vector<double> magnitude;  ///< |G(j w)|, absolute (not dB)
  std::vector<double> phase_deg;  ///< arg G(j w) in degrees, continuous along the grid
};

/// @throws identune::InvalidInput unless the frequencies are finite, >= 0 and strictly
///         increasing.
Bode BodeResponse(const TransferFunction& g, std::span<const double> frequency_rad_per_s);

/// The sampled plant's frequency response G(e^(j w Ts)) (discretization.h) along an
/// increasing grid up to the Nyquist frequency pi/Ts: what an empirical estimate from
/// held-input data measures. The phase is continuous in the same way: the part without the
/// whole-sample delay, G(z) z^d, is unwrapped along the grid and -w Ts d is added in closed
/// form, so the phase equals BodeResponse's at low frequency and falls with the deadtime.
/// @throws identune::InvalidInput as above, or for a frequency above pi/Ts (1e-12 relative
///         rounding accepted).
Bode BodeResponse(const SampledPlant& plant, std::span<const double> frequency_rad_per_s);

/// `count` frequencies spaced evenly in log10 from `first` to `last` inclusive.
/// @throws identune::InvalidInput unless 0 < first < last and count >= 2.
std::vector<double> LogSpace(double first, double last, int count);

}  // namespace identune::analysis
