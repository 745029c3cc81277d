#include "identune/ident/spectral_analysis.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <string_view>
#include <unsupported/Eigen/FFT>

#include "identune/analysis/error.h"

namespace identune::ident {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = std::numbers::pi;
constexpr double kDegPerRad = 180.0 / kPi;
constexpr std::size_t kMinSegment = 16;
constexpr std::size_t kMinRuleSegment = 32;
// Input power below this share of its largest value is none (FFT rounding is ~1e-32).
constexpr double kNoPowerShare = 1e-8;
// The last reliable bins that give the slope for the phase prediction.
constexpr std::size_t kSlopeBins = 8;

std::size_t FloorPow2(double x) {
  std::size_t p = 1;
  while (static_cast<double>(2 * p) <= x) p *= 2;
  return p;
}
std::size_t CeilPow2(double x) {
  std::size_t p = 1;
  while (static_cast<double>(p) < x) p *= 2;
  return p;
}

struct SegmentChoice {
  std::size_t length = 0;
  bool limited = false;
};

SegmentChoice ChooseSegment(const SpectralOptions& options, double Ts, std::size_t total,
                            std::size_t longest) {
  if (options.segment_samples > 0) {
    const auto length = static_cast<std::size_t>(options.segment_samples);
    if (length > longest || 2 * length > total) {
      throw InvalidInput(fmt::format(
          "segment length L = {} needs records of at least L samples and 2 L in all; the "
          "longest record has {} and all have {}",
          length, longest, total));
    }
    return {length, false};
  }
  if (total < 8 * kMinRuleSegment || longest < kMinRuleSegment) {
    throw InvalidInput(
        fmt::format("spectral analysis needs at least {} samples (and a record of {}), got {}",
                    8 * kMinRuleSegment, kMinRuleSegment, total));
  }
  const double n = static_cast<double>(total);
  const std::size_t cap = FloorPow2(std::min(n / 8.0, static_cast<double>(longest)));
  std::size_t wanted = 0;
  if (options.response_length_s > 0.0) {
    const double bias = 8.0 * options.response_length_s / Ts;
    wanted = std::max(
        {bias > 1e15 ? std::size_t{1} << 50 : CeilPow2(bias), CeilPow2(n / 32.0), kMinRuleSegment});
  } else {
    wanted = std::max(FloorPow2(n / 16.0), kMinRuleSegment);
  }
  if (wanted <= cap) return {wanted, false};
  return {cap, options.response_length_s > 0.0 &&
                   8.0 * options.response_length_s / Ts > static_cast<double>(cap)};
}

void CheckFinite(std::span<const double> x, std::string_view name, std::size_t record) {
  for (std::size_t k = 0; k < x.size(); ++k) {
    if (!std::isfinite(x[k])) {
      throw InvalidInput(
          fmt::format("spectral analysis: record {}: {}[{}] = {} is not a finite "
                      "number",
                      record + 1, name, k, x[k]));
    }
  }
}

bool IsConstant(std::span<const double> x) {
  return x.empty() || std::all_of(x.begin(), x.end(), [&](double v) { return v == x.front(); });
}

// Sums of Welch's segment spectra over every record, bins 0 .. L/2.
struct SpectralSums {
  std::vector<double> uu, yy;
  std::vector<std::complex<double>> yu;
  int segments = 0;
  int adjacent_pairs = 0;  // overlapping neighbours within a record
};

SpectralSums AccumulateSegments(std::span<const SpectralRecord> records, std::size_t length) {
  const std::size_t half = length / 2, hop = length / 2;
  std::vector<double> window(length);
  for (std::size_t j = 0; j < length; ++j) {
    const double s = std::sin(kPi * static_cast<double>(j) / static_cast<double>(length));
    window[j] = s * s;
  }
  SpectralSums sums;
  sums.uu.assign(half + 1, 0.0);
  sums.yy.assign(half + 1, 0.0);
  sums.yu.assign(half + 1, {0.0, 0.0});
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> segment(length), spectrum(length);
  for (const SpectralRecord& record : records) {
    int in_record = 0;
    for (std::size_t start = 0; start + length <= record.u.size(); start += hop, ++in_record) {
      double mean_u = 0.0, mean_y = 0.0;
      for (std::size_t j = 0; j < length; ++j) {
        mean_u += record.u[start + j];
        mean_y += record.y[start + j];
      }
      mean_u /= static_cast<double>(length);
      mean_y /= static_cast<double>(length);
      // One complex transform for both real signals: z = u + i y.
      for (std::size_t j = 0; j < length; ++j) {
        segment[j] = {window[j] * (record.u[start + j] - mean_u),
                      window[j] * (record.y[start + j] - mean_y)};
      }
      fft.fwd(spectrum, segment);
      for (std::size_t k = 0; k <= half; ++k) {
        const std::complex<double> z = spectrum[k];
        const std::complex<double> z_mirror = std::conj(spectrum[(length - k) % length]);
        const std::complex<double> uk = 0.5 * (z + z_mirror);
        const std::complex<double> yk = std::complex<double>(0.0, -0.5) * (z - z_mirror);
        sums.uu[k] += std::norm(uk);
        sums.yy[k] += std::norm(yk);
        sums.yu[k] += yk * std::conj(uk);
      }
    }
    sums.segments += in_record;
    sums.adjacent_pairs += std::max(0, in_record - 1);
  }
  return sums;
}

// (sum w_j w_{j+L/2})^2 / (sum w_j^2)^2 for the periodic Hann window: exactly 1/9.
constexpr double kHannHalfOverlapCorrelation = 1.0 / 9.0;

// Least-squares slope of the last few (w, phase) points.
double Slope(const std::vector<double>& w, const std::vector<double>& phase) {
  const std::size_t n = w.size();
  double mw = 0.0, mp = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    mw += w[i];
    mp += phase[i];
  }
  mw /= static_cast<double>(n);
  mp /= static_cast<double>(n);
  double sww = 0.0, swp = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sww += (w[i] - mw) * (w[i] - mw);
    swp += (w[i] - mw) * (phase[i] - mp);
  }
  return sww > 0.0 ? swp / sww : 0.0;
}

}  // namespace

bool SpectralOptions::IsValid(std::string* why) const {
  std::string reason;
  if (segment_samples < 0 || (segment_samples > 0 && segment_samples < 16)) {
    reason = fmt::format("segment_samples must be 0 (the rule) or >= 16, got {}", segment_samples);
  } else if (!std::isfinite(response_length_s) && response_length_s != kInf) {
    reason = fmt::format("response_length_s must be a number >= 0, got {}", response_length_s);
  } else if (!(response_length_s >= 0.0)) {
    reason = fmt::format("response_length_s must be >= 0, got {}", response_length_s);
  } else if (!(confidence > 0.0 && confidence < 1.0)) {
    reason = fmt::format("confidence must be in (0, 1), got {}", confidence);
  } else if (!(max_relative_radius > 0.0 && max_relative_radius < 1.0)) {
    reason = fmt::format("max_relative_radius must be in (0, 1), got {}", max_relative_radius);
  } else if (points < 0) {
    reason = fmt::format("points must be >= 0, got {}", points);
  }
  if (reason.empty()) return true;
  if (why != nullptr) *why = reason;
  return false;
}

EmpiricalFrequencyResponse EstimateFrequencyResponse(std::span<const SpectralRecord> records,
                                                     double Ts, const SpectralOptions& options) {
  if (!std::isfinite(Ts) || Ts <= 0.0) {
    throw InvalidInput(fmt::format("sample time Ts must be finite and > 0, got {}", Ts));
  }
  ThrowIfInvalid(options);
  std::size_t total = 0, longest = 0;
  bool input_moves = false, output_moves = false;
  for (std::size_t r = 0; r < records.size(); ++r) {
    const SpectralRecord& record = records[r];
    if (record.u.size() != record.y.size()) {
      throw InvalidInput(fmt::format(
          "spectral analysis needs equal records, got {} input and {} output samples in record {}",
          record.u.size(), record.y.size(), r + 1));
    }
    CheckFinite(record.u, "input", r);
    CheckFinite(record.y, "output", r);
    input_moves = input_moves || !IsConstant(record.u);
    output_moves = output_moves || !IsConstant(record.y);
    total += record.u.size();
    longest = std::max(longest, record.u.size());
  }
  if (!input_moves || !output_moves) {
    throw InvalidInput(fmt::format("spectral analysis is undefined: the {} is constant",
                                   input_moves ? "output" : "input"));
  }
  const SegmentChoice choice = ChooseSegment(options, Ts, total, longest);
  const std::size_t length = choice.length;
  const SpectralSums sums = AccumulateSegments(records, length);
  if (sums.segments < 2) {
    throw InvalidInput(fmt::format(
        "spectral analysis needs at least 2 segments of L = {} samples, the records hold {}",
        length, sums.segments));
  }

  EmpiricalFrequencyResponse result;
  result.segment_samples = static_cast<int>(length);
  result.segments = sums.segments;
  const double k_segments = sums.segments;
  result.effective_averages =
      k_segments * k_segments /
      (k_segments + 2.0 * kHannHalfOverlapCorrelation * static_cast<double>(sums.adjacent_pairs));
  result.resolution_rad_per_s = 2.0 * kPi / (static_cast<double>(length) * Ts);
  result.confidence = options.confidence;
  result.segment_limited = choice.limited;
  // r^2 = factor (1 - g2) / g2, the F quantile of Goodman's distribution in closed form.
  const double radius_factor =
      std::pow(1.0 - options.confidence, -1.0 / (result.effective_averages - 1.0)) - 1.0;

  const std::size_t half = length / 2;
  const double largest_input = *std::max_element(sums.uu.begin() + 1, sums.uu.end());
  std::vector<double> phase(half + 1, kNan);
  std::vector<double> history_w, history_phase;  // the last reliable bins
  double previous = 0.0;
  bool have_previous = false;
  result.reliable.assign(half + 1, 0);
  std::vector<double> radius(half + 1, kInf), coherence(half + 1, 0.0);
  std::vector<std::complex<double>> response(half + 1, {kNan, kNan});
  for (std::size_t k = 1; k <= half; ++k) {
    const double w = static_cast<double>(k) * result.resolution_rad_per_s;
    if (!(sums.uu[k] > kNoPowerShare * largest_input)) continue;
    const std::complex<double> g = sums.yu[k] / sums.uu[k];
    response[k] = g;
    coherence[k] = sums.yy[k] > 0.0
                       ? std::clamp(std::norm(sums.yu[k]) / (sums.uu[k] * sums.yy[k]), 0.0, 1.0)
                       : 0.0;
    radius[k] =
        coherence[k] > 0.0 ? std::sqrt(radius_factor * (1.0 - coherence[k]) / coherence[k]) : kInf;
    double predicted = 0.0;
    if (history_w.size() >= 2) {
      predicted = history_phase.back() + Slope(history_w, history_phase) * (w - history_w.back());
    } else if (!history_w.empty()) {
      predicted = history_phase.back();
    } else if (have_previous) {
      predicted = previous;
    }
    double p = std::arg(g);
    if (have_previous || !history_w.empty()) {
      p += 2.0 * kPi * std::round((predicted - p) / (2.0 * kPi));
    }
    phase[k] = p;
    previous = p;
    have_previous = true;
    if (radius[k] <= options.max_relative_radius) {
      result.reliable[k] = 1;
      history_w.push_back(w);
      history_phase.push_back(p);
      if (history_w.size() > kSlopeBins) {
        history_w.erase(history_w.begin());
        history_phase.erase(history_phase.begin());
      }
    }
  }

  // The kept bins.
  std::vector<std::size_t> kept;
  if (options.points == 0 || static_cast<std::size_t>(options.points) >= half) {
    for (std::size_t k = 1; k <= half; ++k) kept.push_back(k);
  } else {
    const double count = options.points;
    for (int i = 0; i < options.points; ++i) {
      const double fraction = options.points == 1 ? 1.0 : i / (count - 1.0);
      const auto k = static_cast<std::size_t>(
          std::clamp(std::round(std::pow(static_cast<double>(half), fraction)), 1.0,
                     static_cast<double>(half)));
      if (kept.empty() || kept.back() != k) kept.push_back(k);
    }
  }
  std::vector<std::uint8_t> reliable;
  for (const std::size_t k : kept) {
    const double w = static_cast<double>(k) * result.resolution_rad_per_s;
    const std::complex<double> g = response[k];
    const double r = radius[k];
    const double magnitude = std::abs(g);
    result.frequency_rad_per_s.push_back(w);
    result.response.push_back(g);
    result.magnitude_db.push_back(20.0 * std::log10(magnitude));
    result.phase_deg.push_back(phase[k] * kDegPerRad);
    result.coherence.push_back(coherence[k]);
    result.relative_radius.push_back(r);
    const bool inside = r < 1.0 && std::isfinite(magnitude);
    result.magnitude_db_low.push_back(inside ? 20.0 * std::log10(magnitude * (1.0 - r)) : kNan);
    result.magnitude_db_high.push_back(std::isfinite(r) ? 20.0 * std::log10(magnitude * (1.0 + r))
                                                        : kNan);
    const double spread = inside ? std::asin(r) * kDegPerRad : kNan;
    result.phase_deg_low.push_back(phase[k] * kDegPerRad - spread);
    result.phase_deg_high.push_back(phase[k] * kDegPerRad + spread);
    reliable.push_back(result.reliable[k]);
  }
  result.reliable = std::move(reliable);
  return result;
}

EmpiricalFrequencyResponse EstimateFrequencyResponse(std::span<const double> u,
                                                     std::span<const double> y, double Ts,
                                                     const SpectralOptions& options) {
  const SpectralRecord record{u, y};
  return EstimateFrequencyResponse(std::span(&record, 1), Ts, options);
}

EstimateAgreement CompareWithEstimate(const EmpiricalFrequencyResponse& estimate,
                                      const analysis::SampledPlant& plant) {
  EstimateAgreement agreement;
  double sum_db = 0.0, sum_deg = 0.0;
  for (std::size_t i = 0; i < estimate.frequency_rad_per_s.size(); ++i) {
    if (estimate.reliable[i] == 0) continue;
    const std::complex<double> model =
        plant.Evaluate(std::polar(1.0, estimate.frequency_rad_per_s[i] * plant.Ts()));
    const std::complex<double> g = estimate.response[i];
    ++agreement.reliable_bins;
    if (std::abs(model - g) <= estimate.relative_radius[i] * std::abs(g)) ++agreement.inside_band;
    const double error_db = 20.0 * std::log10(std::abs(model) / std::abs(g));
    const double error_deg = std::arg(model / g) * kDegPerRad;
    sum_db += error_db * error_db;
    sum_deg += error_deg * error_deg;
  }
  const double n = agreement.reliable_bins;
  agreement.rms_error_db = n > 0 ? std::sqrt(sum_db / n) : kNan;
  agreement.rms_error_deg = n > 0 ? std::sqrt(sum_deg / n) : kNan;
  return agreement;
}

double ResponseLengthS(const analysis::TransferFunction& g) {
  double slowest = kInf;  // the smallest |Re p|
  for (const std::complex<double>& p : g.Poles()) {
    // An integrator (a pole at the origin, exactly 0 in the integrating structures) has no
    // settling time, and needs none: its impulse response is a step once the lag behind it
    // has settled, so the lag and the deadtime set the length.
    if (p == 0.0) continue;
    if (p.real() >= 0.0) return kInf;
    slowest = std::min(slowest, -p.real());
  }
  // A static gain (no poles) responds within its deadtime.
  return g.delay_s() + (std::isinf(slowest) ? 0.0 : 4.0 / slowest);
}

}  // namespace identune::ident
