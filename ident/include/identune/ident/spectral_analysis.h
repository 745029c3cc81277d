// Empirical (non-parametric) frequency response from input/output data by Blackman-Tukey
// spectral analysis, as MATLAB's `spa`. It assumes nothing about model order or deadtime,
// so it is the reference a fitted transfer function is compared with: where the fitted
// model's Bode plot leaves the empirical one (at coherence near 1), the model is wrong.
//
//   SpectralOptions options;                     // M = min(floor(N/10), 30)
//   const EmpiricalFrequencyResponse g =
//       EstimateFrequencyResponse(data.u(), data.y(), data.Ts(), frequencies, options);
//
// With u and y the recorded input and output, means removed, N samples, lag window M:
//   R_u(tau)  = (1/N) sum_{k} u[k+tau] u[k]        biased covariances, |tau| <= M, the
//   R_y(tau)  = (1/N) sum_{k} y[k+tau] y[k]        sums over the k with both indices
//   R_yu(tau) = (1/N) sum_{k} y[k+tau] u[k]        in 0..N-1
//   W(tau) = 0.5 (1 + cos(pi tau / M))             Hann lag window, W(+-M) = 0
//   Phi_u(w)  = sum_{tau=-M}^{M} W(tau) R_u(tau)  e^{-i w tau Ts}   (real)
//   Phi_y(w)  = sum_{tau=-M}^{M} W(tau) R_y(tau)  e^{-i w tau Ts}   (real)
//   Phi_yu(w) = sum_{tau=-M}^{M} W(tau) R_yu(tau) e^{-i w tau Ts}
//   G(e^{i w Ts}) = Phi_yu(w) / Phi_u(w),   coherence = |Phi_yu|^2 / (Phi_u Phi_y).
// The sign convention makes y[k] = u[k-3] give G = e^{-3 i w Ts} (phase -3 w Ts).
// The coherence is the fraction of the output spectrum explained linearly by the input:
// 1 for noise-free linear data, |G|^2 Phi_u / (|G|^2 Phi_u + Phi_v) with output noise v.
//
// Resolution and variance: the lag window smooths the spectra over a band of half-height
// half-width about pi/(M Ts) rad/s, so features narrower than that (a resonance, the
// ripple of a long deadtime) are flattened and the magnitude is biased low near peaks; at
// the same time the estimate averages about N/M independent values, so its relative
// standard deviation scales like sqrt(M/N). A larger M resolves sharper features with more
// variance; a smaller M gives smooth but biased curves. Even for a smooth plant the window
// shrinks the impulse response: a pure delay of d samples comes out with magnitude W(d).
//
// WARNING: the estimate is that of the open-loop plant only for open-loop data; with
// feedback the output noise reaches the input and G is biased towards -1/controller.
// Frequencies where the input has no power (above the excitation bandwidth) give
// meaningless G with low coherence: read the coherence before the Bode plot. The Hann
// spectral window has small negative side lobes (-2.7 % of its peak), so for an input
// with line spectra (a few sines) Phi_u can come out <= 0 away from the lines; such
// frequencies are reported as NaN (see EmpiricalFrequencyResponse).
#pragma once

#include <complex>
#include <span>
#include <string>
#include <vector>

namespace identune::ident {

struct SpectralOptions {
  /// M, the lag window width [samples]: covariances up to lag M - 1 contribute. 0 selects
  /// MATLAB's default min(floor(N / 10), 30). Otherwise 2 <= M < N / 2.
  int lag_window = 0;

  /// False, with the reason in *why, when lag_window is negative or 1. The bound
  /// M < N / 2 depends on the data and is checked by EstimateFrequencyResponse.
  bool IsValid(std::string* why) const;
};

/// The empirical frequency response at the requested frequencies, in their order.
/// Where Phi_u(w) <= 0 (no usable input power) response, magnitude_db and phase_deg are
/// NaN and coherence is 0; the phase unwrapping skips such points.
struct EmpiricalFrequencyResponse {
  std::vector<double> frequency_rad_per_s;     ///< w, as requested [rad/s]
  std::vector<std::complex<double>> response;  ///< G(e^{i w Ts}) [output unit/input unit]
  std::vector<double> magnitude_db;            ///< 20 log10 |G| [dB]
  std::vector<double> phase_deg;  ///< arg G, unwrapped [deg] (see EstimateFrequencyResponse)
  std::vector<double> coherence;  ///< squared coherence, clamped to [0, 1]
  int lag_window = 0;             ///< the M used [samples]
};

/// Blackman-Tukey estimate of the frequency response from u to y with a Hann lag window.
/// The phase is continuous along the requested frequencies: the first value is in
/// [-180, 180], each next one differs from its predecessor by at most 180 degrees, so a
/// delay's phase keeps falling past -180 degrees. Give the frequencies increasing and
/// dense enough that the phase moves less than 180 degrees between neighbours.
/// @param u input [input unit], N samples.
/// @param y output [output unit], N samples, recorded with u.
/// @param Ts sample time [s], finite and > 0.
/// @param frequency_rad_per_s each finite, 0 < w <= pi/Ts (the Nyquist frequency; an
///        excess of 1e-12 pi/Ts is accepted as rounding). May be empty.
/// @param options lag window M, see SpectralOptions.
/// Cost O(N M + F M) for F frequencies.
/// @throws identune::InvalidInput if the sizes differ, a sample is not finite, u or y is
///         constant, Ts is not finite and positive, a frequency is outside (0, pi/Ts],
///         the options are invalid, M >= N / 2, or N < 20 with the default M.
EmpiricalFrequencyResponse EstimateFrequencyResponse(std::span<const double> u,
                                                     std::span<const double> y, double Ts,
                                                     std::span<const double> frequency_rad_per_s,
                                                     const SpectralOptions& options = {});

}  // namespace identune::ident
