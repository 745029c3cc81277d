// Empirical (non-parametric) frequency response from input/output data by Welch's averaged
// periodograms (the H1 estimate, as scipy's csd/welch and MATLAB's tfestimate), with a
// segment length chosen from the record and the plant's response length, and a confidence
// band from the coherence and the number of averages. It assumes nothing about model
// order or deadtime, so it is the reference a fitted transfer function is compared with:
// where a model's sampled response leaves the band at reliable frequencies, it is wrong.
//
//   SpectralOptions options;
//   options.response_length_s = ResponseLengthS(model);    // from a fitted model, or 0
//   options.points = 120;                                  // log-spaced bins kept
//   const EmpiricalFrequencyResponse g =
//       EstimateFrequencyResponse(data.u(), data.y(), data.Ts(), options);
//
// Method. Each record is cut into segments of L samples overlapping by L/2; each segment's
// mean is removed and it is multiplied by the periodic Hann window w[j] = sin^2(pi j/L).
// With U_s[k], Y_s[k] the DFTs (sum_j x[j] e^{-2 pi i j k/L}) of segment s,
//   S_u[k] = sum_s |U_s[k]|^2,  S_y[k] = sum_s |Y_s[k]|^2,  S_yu[k] = sum_s Y_s[k] conj(U_s[k])
//   G(e^{i w_k Ts}) = S_yu / S_u,   coherence g2 = |S_yu|^2 / (S_u S_y),
// at the bins w_k = 2 pi k / (L Ts), k = 1 .. L/2 (the last one is the Nyquist frequency).
// y[k] = u[k-3] gives G = e^{-3 i w Ts}. The estimate is of the sampled system from u[k] to
// y[k]: for an input held between samples (a DAC, identune's simulations) that is the ZOH
// equivalent of the plant (analysis/discretization.h), not G(j w) itself.
//
// Segment length (the resolution rule). A segment must be long compared with the plant's
// impulse response, or the output of a segment holds responses to inputs from before it
// and the estimate is biased (leakage; MATLAB spa's default lag window of 30 samples fails
// this way on any plant slower than 30 samples). With R the response length in samples
// (SpectralOptions::response_length_s / Ts), N the samples of all records and M the
// longest record, L is the smallest power of two >= max(8 R, N/32, 32), reduced to the
// largest power of two <= min(N/8, M) when it exceeds that. So there are at least 15
// segments (the variance) and at most about 63: more would narrow the random band below
// the leakage error, which falls only as R/L; each segment is at least 8 response lengths
// long wherever the record allows it; where it does not, `segment_limited` is set and
// features narrower than 2 pi/(L Ts) (a sharp resonance) come out flattened. With R
// unknown (0), L is the largest power of two <= max(N/16, 32), reduced as above.
// `segment_samples` overrides the rule.
//
// Uncertainty. The band is the confidence region of Bendat & Piersol / Goodman for the H1
// estimate with n_d independent averages: with probability `confidence` the true response
// lies in the disc |G - G_hat| <= r |G_hat| with
//   r = sqrt((alpha^(-1/(n_d - 1)) - 1) (1 - g2) / g2),   alpha = 1 - confidence,
// so magnitude in [20 log10 |G_hat|(1 - r), 20 log10 |G_hat|(1 + r)] and phase within
// +- asin(r) (r < 1). Overlapping Hann segments are correlated (rho = (sum w_j w_{j+L/2})^2
// / (sum w_j^2)^2 = 1/9 for adjacent ones), so n_d = K^2 / (K + 2 rho (K - records)) for K
// segments. A bin is `reliable` when the input carries power there (S_u above 1e-8 times
// its largest value) and r <= max_relative_radius (0.5: magnitude within -6/+3.5 dB and
// phase within 30 degrees); others are still reported, marked unreliable. The band is
// that of the random error; the leakage error left by segments of only 8 response lengths
// is not in it. With a white or PRBS input the band holds the exact response at about 95 %
// of the bins; with steps (whose power at a bin is small next to the low-frequency power
// that leaks) at the shortest segments, at about 70 % (tests/ident/spectral_analysis_test).
//
// WARNING: the estimate is that of the open-loop plant only for open-loop data; with
// feedback the output noise reaches the input and G is biased towards -1/controller. Input
// noise (errors in the recorded u) biases H1 low; output noise does not bias it.
#pragma once

#include <complex>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "identune/analysis/discretization.h"
#include "identune/analysis/transfer_function.h"

namespace identune::ident {

struct SpectralOptions {
  /// L, the segment length [samples]; 0 applies the resolution rule above. Otherwise >= 16
  /// and at most the longest record.
  int segment_samples = 0;
  /// The plant's impulse-response length [s] (deadtime plus settling), for the rule; 0 when
  /// unknown. ResponseLengthS gives it for a fitted model. >= 0.
  double response_length_s = 0.0;
  /// Confidence level of the band, in (0, 1).
  double confidence = 0.95;
  /// A bin is reliable when its band's relative radius r is at most this, in (0, 1).
  double max_relative_radius = 0.5;
  /// Bins kept: 0 keeps all L/2; otherwise those nearest to `points` frequencies spaced
  /// evenly in log10 from the first bin to the Nyquist frequency, each bin once (so fewer
  /// at the low end, where the bins are sparse). >= 0.
  int points = 0;

  /// False, with the reason in *why, when a field breaks its rule. Bounds that depend on
  /// the data are checked by EstimateFrequencyResponse.
  bool IsValid(std::string* why) const;
};

/// One recording's samples, for an estimate pooled over several experiments.
struct SpectralRecord {
  std::span<const double> u;  ///< input [input unit]
  std::span<const double> y;  ///< output [output unit], as many samples as u
};

/// The estimate at the kept bins, in increasing frequency. NaN marks what does not exist:
/// response, magnitude and phase where S_u = 0, the band's lower magnitude and both phase
/// limits where r >= 1 (the disc contains 0).
struct EmpiricalFrequencyResponse {
  std::vector<double> frequency_rad_per_s;     ///< bin frequencies 2 pi k/(L Ts) [rad/s]
  std::vector<std::complex<double>> response;  ///< G(e^{i w Ts}) [output unit/input unit]
  std::vector<double> magnitude_db;            ///< 20 log10 |G| [dB]
  /// arg G [deg], unwrapped along every bin (before any thinning): the first bin's branch
  /// is in (-180, 180], each next one is the branch nearest the phase predicted from the
  /// reliable bins before it (their last value and slope), so a deadtime's phase keeps
  /// falling across gaps of unreliable bins.
  std::vector<double> phase_deg;
  std::vector<double> coherence;          ///< squared coherence g2, in [0, 1]
  std::vector<double> relative_radius;    ///< r, the band's radius over |G|; inf for g2 = 0
  std::vector<double> magnitude_db_low;   ///< lower end of the band [dB]
  std::vector<double> magnitude_db_high;  ///< upper end of the band [dB]
  std::vector<double> phase_deg_low;      ///< phase_deg - asin(r) [deg]
  std::vector<double> phase_deg_high;     ///< phase_deg + asin(r) [deg]
  std::vector<std::uint8_t> reliable;     ///< 1 where the bin is reliable (see above)
  int segment_samples = 0;                ///< L
  int segments = 0;                       ///< K, over all records
  double effective_averages = 0.0;        ///< n_d
  double resolution_rad_per_s = 0.0;      ///< the bin spacing 2 pi/(L Ts)
  double confidence = 0.0;                ///< of the band, as given
  /// The rule wanted segments of 8 response lengths, longer than the records allow.
  bool segment_limited = false;
};

/// Welch's estimate of the frequency response from u to y, pooled over the records (each
/// cut into its own segments; a record shorter than L contributes none).
/// @param records the experiments, each finite, with equal u and y lengths.
/// @param Ts sample time [s], finite and > 0, the same for every record.
/// Cost O(N log L) for N samples in all.
/// @throws identune::InvalidInput if a record's sizes differ, a sample is not finite, the
///         input or the output is constant in every record, Ts is not finite and positive,
///         the options are invalid, fewer than 2 segments fit (fewer than 256 samples with
///         the rule, or L more than the longest record or half of all samples).
EmpiricalFrequencyResponse EstimateFrequencyResponse(std::span<const SpectralRecord> records,
                                                     double Ts,
                                                     const SpectralOptions& options = {});

/// One record: the same as the call above with a single SpectralRecord.
EmpiricalFrequencyResponse EstimateFrequencyResponse(std::span<const double> u,
                                                     std::span<const double> y, double Ts,
                                                     const SpectralOptions& options = {});

/// How well a model explains the estimate: it is compared, as its sampled response
/// G(e^{i w Ts}) at the estimate's Ts, with the reliable bins only.
struct EstimateAgreement {
  int reliable_bins = 0;  ///< bins compared
  int inside_band = 0;    ///< of them, those whose band holds the model's response
  /// Root mean square of the magnitude error [dB] and of the phase error on the branch
  /// nearest 0 [deg] over the compared bins; NaN when there are none.
  double rms_error_db = 0.0;
  double rms_error_deg = 0.0;
};

/// The model against the estimate (which must come from data sampled at plant.Ts()).
EstimateAgreement CompareWithEstimate(const EmpiricalFrequencyResponse& estimate,
                                      const analysis::SampledPlant& plant);

/// The response length the rule wants for a plant: its deadtime plus 4 time constants of
/// its slowest pole (4 / |Re p|, the envelope down to 2 %) [s]. A pole at the origin (an
/// integrator, whose impulse response is a step once its lag has settled) does not count.
/// Another pole at or right of the imaginary axis has no settling time: the result is then
/// +inf, which makes the rule take the longest segment the records allow.
double ResponseLengthS(const analysis::TransferFunction& g);

}  // namespace identune::ident
