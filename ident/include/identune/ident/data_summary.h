// DataSummary: what a user should know about a recording before identifying a model.
//
// Summarize computes descriptive statistics of the input and output, a rough estimate of
// the dominant time constant, and a list of warnings about properties that make
// identification fail or mislead: an input that never changes, a saturated or coarsely
// quantised output, too few or far too many samples per time constant, and a time column
// that looks like milliseconds or sample numbers rather than seconds.
//
// Usage:
//   const identune::ident::DataSummary summary = identune::ident::Summarize(data);
//   for (const std::string& warning : summary.warnings) {
//     std::cerr << "warning: " << warning << "\n";
//   }
//   if (summary.time_constant_estimate_s) { ... *summary.time_constant_estimate_s ... }
//
// The time constant is the first-order start with deadtime that the fit's deadtime scan
// picks (process_fit.h): a first-order ARX y[k] = a y[k-1] + b u[k-1-d] + c at each
// candidate whole-sample delay d up to a fifth of the record, each scored by its simulation
// error, on the first 20000 samples; tau = -Ts / ln(a).
//
// WARNING: the estimate is for sampling advice only, not a model. It sees only the dominant
// pole; behind a dead zone or in closed loop it is biased.
// WARNING: the saturation rule looks only at how often the output sits exactly at its
// extremes. The initial rest (the leading run of samples equal to y[0]) is not counted,
// but a noise-free (simulated) or coarsely quantised response that settles exactly at its
// final value also triggers it.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "identune/ident/data_features.h"
#include "identune/ident/io_data.h"

namespace identune::ident {

/// Descriptive statistics of one signal, in the signal's unit.
struct SignalStatistics {
  double min = 0.0;
  double max = 0.0;
  double mean = 0.0;
  /// Population standard deviation (divides by n).
  double std = 0.0;
};

/// The result of Summarize.
struct DataSummary {
  /// Number of samples.
  std::size_t samples = 0;
  /// Sample time [s].
  double Ts = 0.0;
  /// time.back() - time.front() [s].
  double duration_s = 0.0;
  SignalStatistics input;
  SignalStatistics output;
  /// Dominant time constant [s] from the deadtime scan's first-order start; std::nullopt
  /// when input or output is constant or the scan finds no stable first-order start.
  std::optional<double> time_constant_estimate_s;
  /// Share of the samples [0, 1] exactly at the output's maximum or minimum (the larger),
  /// not counting an initial rest; 0 for a constant output.
  double saturated_share = 0.0;
  /// Integrating behaviour and dead-zone evidence (DetectFeatures, data_features.h).
  DataFeatures features;
  /// One sentence each, lower case without a final period like the library's error
  /// messages, naming the signal and the numbers behind the warning. Empty: nothing
  /// stood out.
  std::vector<std::string> warnings;
};

/// Share of samples [0, 1] exactly at the output minimum or maximum from which the output
/// is reported as saturated.
inline constexpr double kSaturationShare = 0.05;
/// Share of samples [0, 1] at the output minimum or maximum above which a recording cannot
/// be identified (ThrowIfUnidentifiable): the output hardly carries the plant's response.
inline constexpr double kMaxSaturatedShare = 0.5;
/// Fewest quantisation levels (range / quantum) below which the output is reported as
/// quantised.
inline constexpr double kMinQuantisationLevels = 200.0;
/// Samples per time constant (tau / Ts) below which the sampling is reported as too slow.
inline constexpr double kMinSamplesPerTimeConstant = 5.0;
/// Samples per time constant above which the data is reported as heavily oversampled.
inline constexpr double kMaxSamplesPerTimeConstant = 2000.0;

/// Summarises a recording; never throws for a valid IoData.
///
/// Warnings, each emitted when its rule holds:
///   - the input never changes (max == min): nothing to identify;
///   - the output never changes;
///   - the output sits exactly at its maximum (or minimum) in at least kSaturationShare of
///     the samples, not counting the initial rest: probably saturated or clipped (the
///     share is given);
///   - the output looks quantised: the quantum, estimated as the smallest non-zero gap
///     between sorted distinct values (gaps below 1e-9 of the range count as rounding
///     noise), gives fewer than kMinQuantisationLevels levels over the range, and values
///     repeat (at most half the samples are distinct), so that a short unquantised record
///     is not mistaken for a quantised one;
///   - tau / Ts < kMinSamplesPerTimeConstant or > kMaxSamplesPerTimeConstant;
///   - Ts >= 1 s and every time stamp is an integer: the time column is probably in
///     milliseconds or sample numbers;
///   - DetectFeatures shows a dead zone: "the output y does not move for |u| below about
///     2: a dead zone (static friction)?" (for u between the edges when they are not
///     symmetric about 0, from one edge when the record reaches only one side);
///   - DetectFeatures shows an integrating plant: "the output y ramps under constant
///     input (20 of 23 holds): an integrating plant (a position signal?)".
DataSummary Summarize(const IoData& data);

/// Refuses a recording that no model fit can use: one whose output sits at its limit in
/// more than kMaxSaturatedShare of the samples (summary.saturated_share). A fit would
/// model the limit, not the plant.
/// @throws identune::InvalidInput "the output sits at its limit in 90 % of the samples: a
///   record saturated for most of its length cannot be identified; record again with a
///   smaller input amplitude".
void ThrowIfUnidentifiable(const DataSummary& summary);

}  // namespace identune::ident
