// IoData: one recorded single-input single-output experiment, uniformly sampled.
//
// An IoData holds the time stamps, the input u and the output y of one experiment,
// together with the sample time Ts and the signals' names and units. It is a value type:
// the constructor checks every rule below and the object never changes afterwards, so
// code that receives an IoData may rely on it without checking again.
//
// Usage:
//   // From a recording with its own time stamps [s]:
//   identune::ident::IoData data(time, u, y, /*Ts=*/0.001,
//                                {.input_name = "volts", .output_name = "speed",
//                                 .output_unit = "rad/s"});
//   // From samples alone (time = k * Ts, k = 0, 1, ...):
//   auto data2 = identune::ident::IoData::FromSamples(u, y, /*Ts=*/0.01);
//   double t_end = data.time().back();  // data.duration_s() == t_end - data.time().front()
//
// Rules the constructor enforces (each violation throws identune::InvalidInput with a
// message that names the rule and the offending value):
//   - time, u and y have the same length, at least kMinSamples;
//   - every value is finite (no NaN, no Inf);
//   - time is strictly increasing;
//   - sampling is uniform: every step time[k] - time[k-1] lies within 1 % of the median
//     step;
//   - Ts is positive, finite and within 1 % of (time.back() - time.front()) / (n - 1).
//
// Ts() returns (time.back() - time.front()) / (n - 1), the mean step of the time vector,
// not the Ts passed in: the two agree within 1 % and the time vector is the measurement.
//
// WARNING: IoData does not know whether the experiment ran in open or closed loop; data
// recorded in closed loop biases open-loop fits (the input is correlated with the noise).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace identune::ident {

/// Names and units of the three signals of an IoData. Units are free text for display
/// ("rad/s", "V"); empty means unknown. Time is always in seconds.
struct IoDataLabels {
  std::string time_name = "time";
  std::string input_name = "u";
  std::string output_name = "y";
  // The {} let designated initializers omit the units without a GCC 12 -Wextra warning.
  std::string input_unit{};
  std::string output_unit{};
};

/// A uniformly sampled single-input single-output recording. Immutable.
class IoData {
 public:
  /// The fewest samples an IoData may hold: fewer carry too little information to fit
  /// even a first-order model with an offset.
  static constexpr std::size_t kMinSamples = 10;

  /// The tolerance of the uniform-sampling and Ts-consistency rules, as a fraction of the
  /// median step (1 %).
  static constexpr double kSamplingTolerance = 0.01;

  /// Builds a recording from time stamps, input and output samples.
  ///
  /// @param time    time stamps [s], strictly increasing and uniformly spaced.
  /// @param u       input samples, u[k] applied at time[k] [input unit].
  /// @param y       output samples, y[k] measured at time[k] [output unit].
  /// @param Ts      the nominal sample time [s]; must agree with the time vector within
  ///                1 %. Ts() afterwards returns the value derived from the time vector.
  /// @param labels  names and units for messages, tables and plots.
  /// @throws identune::InvalidInput when any rule in the file comment is broken.
  IoData(std::vector<double> time, std::vector<double> u, std::vector<double> y, double Ts,
         IoDataLabels labels = {});

  /// Builds a recording whose time stamps are k * Ts, k = 0 .. n-1: for data recorded at a
  /// known fixed rate without time stamps.
  ///
  /// @param u, y    input and output samples, equal lengths, at least kMinSamples.
  /// @param Ts      the sample time [s], positive and finite.
  /// @throws identune::InvalidInput when a rule is broken.
  static IoData FromSamples(std::vector<double> u, std::vector<double> y, double Ts,
                            IoDataLabels labels = {});

  /// Time stamps [s].
  const std::vector<double>& time() const { return time_; }
  /// Input samples [input unit].
  const std::vector<double>& u() const { return u_; }
  /// Output samples [output unit].
  const std::vector<double>& y() const { return y_; }
  /// Sample time [s]: (time.back() - time.front()) / (size() - 1).
  double Ts() const { return Ts_; }
  /// Number of samples, at least kMinSamples.
  std::size_t size() const { return y_.size(); }
  /// time.back() - time.front() [s], that is (size() - 1) * Ts().
  double duration_s() const { return time_.back() - time_.front(); }

  const IoDataLabels& labels() const { return labels_; }
  const std::string& time_name() const { return labels_.time_name; }
  const std::string& input_name() const { return labels_.input_name; }
  const std::string& output_name() const { return labels_.output_name; }
  const std::string& input_unit() const { return labels_.input_unit; }
  const std::string& output_unit() const { return labels_.output_unit; }

 private:
  std::vector<double> time_;
  std::vector<double> u_;
  std::vector<double> y_;
  double Ts_ = 0.0;
  IoDataLabels labels_;
};

}  // namespace identune::ident
