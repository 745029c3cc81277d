#include "identune/ident/data_summary.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "fit_structure.h"
#include "identune/analysis/error.h"

namespace identune::ident {
namespace {

// Gaps between distinct output values smaller than this fraction of the range are taken
// as floating-point noise in printed or scaled values (0.30000000000000004 next to 0.3),
// not as a quantisation step.
constexpr double kRelativeRoundingGap = 1e-9;

SignalStatistics Statistics(const std::vector<double>& values) {
  SignalStatistics statistics;
  const auto [min, max] = std::minmax_element(values.begin(), values.end());
  statistics.min = *min;
  statistics.max = *max;
  const auto n = static_cast<double>(values.size());
  double sum = 0.0;
  for (const double v : values) sum += v;
  statistics.mean = sum / n;
  // Two passes: the one-pass formula loses all digits when the mean dwarfs the spread.
  double squares = 0.0;
  for (const double v : values) squares += (v - statistics.mean) * (v - statistics.mean);
  statistics.std = std::sqrt(squares / n);
  return statistics;
}

// The dominant time constant with the deadtime seen: the first-order start that the fit's
// deadtime scan picks (fit_structure.h: a first-order ARX at each candidate whole-sample
// delay, each scored by its simulation error), on the first kSummarySamples samples (from
// rest, the initial condition the scan assumes). A one-step ARX without delay is blind to a
// deadtime, which it explains by a slow pole (the paper's plant, lags of 45 and 30 ms behind
// 19 ms of deadtime, came out at 0.83 s). Empty when the scan finds no start or an
// integrator.
constexpr std::size_t kSummarySamples = 20000;
std::optional<double> ScanTimeConstant(const IoData& data) {
  const std::size_t n = std::min(data.size(), kSummarySamples);
  const std::vector<double> u(data.u().begin(), data.u().begin() + static_cast<std::ptrdiff_t>(n));
  const std::vector<double> y(data.y().begin(), data.y().begin() + static_cast<std::ptrdiff_t>(n));
  const std::vector<IoData> prefix = {IoData::FromSamples(u, y, data.Ts())};
  const std::vector<std::size_t> counts = {n};
  const auto max_delay = static_cast<int>(fitting::kDefaultDelayFraction * static_cast<double>(n));
  const std::vector<fitting::Start> starts = fitting::BestStarts(
      fitting::CandidateDelays(prefix, counts, max_delay, false),
      [&](int d) { return fitting::DelayStart(prefix, counts, d, InitialCondition::kRest); });
  if (starts.empty() || !std::isfinite(starts.front().cost)) return std::nullopt;
  const double tau = std::exp(starts.front().dynamics[structures::FirstOrderLag::kFirstPole]);
  // The scan clamps its ARX pole to a <= 1 - 1e-6 (tau = 1e6 Ts): there, an integrator or a
  // drift, no time constant.
  constexpr double kClampedSamples = 0.99e6;
  if (!std::isfinite(tau) || !(tau > 0.0) || tau >= kClampedSamples * data.Ts()) {
    return std::nullopt;
  }
  return tau;
}

// Counts the samples exactly at `level`, leaving out the initial rest: a recording that
// starts at rest before the excitation begins sits at its first value for a while, and
// noise-free or quantised data would otherwise report that rest as saturation.
double AddSaturationWarning(const IoData& data, double level, std::string_view which,
                            std::vector<std::string>* warnings) {
  const std::vector<double>& y = data.y();
  const auto rest_end = std::find_if(y.begin(), y.end(), [&](double v) { return v != y.front(); });
  const auto count = std::count(rest_end, y.end(), level);
  const double share = static_cast<double>(count) / static_cast<double>(data.size());
  if (share < kSaturationShare) return share;
  warnings->push_back(fmt::format(
      "the output {} sits exactly at its {} {:.6g} in {:.1f} % of the samples, so it is "
      "probably saturated or clipped",
      data.output_name(), which, level, 100.0 * share));
  return share;
}

void AddQuantizationWarning(const IoData& data, const SignalStatistics& output,
                            std::vector<std::string>* warnings) {
  std::vector<double> sorted = data.y();
  std::sort(sorted.begin(), sorted.end());
  const std::size_t distinct =
      static_cast<std::size_t>(std::unique(sorted.begin(), sorted.end()) - sorted.begin());
  sorted.resize(distinct);
  if (distinct > data.size() / 2) return;  // values hardly repeat: not quantised
  const double range = output.max - output.min;
  double quantum = range;
  for (std::size_t i = 1; i < sorted.size(); ++i) {
    const double gap = sorted[i] - sorted[i - 1];
    if (gap > kRelativeRoundingGap * range) quantum = std::min(quantum, gap);
  }
  const double levels = range / quantum;
  if (levels >= kMinQuantisationLevels) return;
  warnings->push_back(fmt::format(
      "the output {} looks quantised: its values lie on steps of {:.6g}, only about {:.0f} "
      "levels over its range {:.6g}",
      data.output_name(), quantum, levels, range));
}

void AddFeatureWarnings(const IoData& data, const DataFeatures& features,
                        std::vector<std::string>* warnings) {
  const DeadZoneEvidence& zone = features.dead_zone;
  if (zone.shown) {
    std::string where;
    if (zone.lower && zone.upper) {
      const double half = 0.5 * (*zone.upper - *zone.lower);
      where = std::abs(*zone.upper + *zone.lower) <= 0.2 * half
                  ? fmt::format("for |{}| below about {:.3g}", data.input_name(), half)
                  : fmt::format("for {} between about {:.3g} and {:.3g}", data.input_name(),
                                *zone.lower, *zone.upper);
    } else if (zone.lower) {
      where = fmt::format(
          "for {} from about {:.3g} up to at least {:.3g} (the record holds no level beyond)",
          data.input_name(), *zone.lower, zone.flat_input_max);
    } else if (zone.upper) {
      where = fmt::format(
          "for {} from at most {:.3g} up to about {:.3g} (the record holds no level below)",
          data.input_name(), zone.flat_input_min, *zone.upper);
    }
    warnings->push_back(
        fmt::format("the output {} does not move {}: a dead zone (static friction)?",
                    data.output_name(), where));
  }
  if (features.integrating.shown) {
    warnings->push_back(fmt::format(
        "the output {} ramps under constant input ({} of {} holds): an integrating plant (a "
        "position signal?)",
        data.output_name(), features.integrating.ramping_holds, features.holds));
  }
}

bool AllIntegers(const std::vector<double>& values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::floor(v) == v; });
}

}  // namespace

DataSummary Summarize(const IoData& data) {
  DataSummary summary;
  summary.samples = data.size();
  summary.Ts = data.Ts();
  summary.duration_s = data.duration_s();
  summary.input = Statistics(data.u());
  summary.output = Statistics(data.y());

  const bool input_constant = summary.input.min == summary.input.max;
  const bool output_constant = summary.output.min == summary.output.max;
  std::vector<std::string>& warnings = summary.warnings;
  if (input_constant) {
    warnings.push_back(
        fmt::format("the input {} never changes (it is constant at {:.6g}), so there is nothing to "
                    "identify",
                    data.input_name(), summary.input.min));
  }
  if (output_constant) {
    warnings.push_back(fmt::format(
        "the output {} never changes (it is constant at {:.6g}), so there is nothing to "
        "identify",
        data.output_name(), summary.output.min));
  } else {
    summary.saturated_share =
        std::max(AddSaturationWarning(data, summary.output.max, "maximum", &warnings),
                 AddSaturationWarning(data, summary.output.min, "minimum", &warnings));
    AddQuantizationWarning(data, summary.output, &warnings);
  }

  if (!input_constant && !output_constant) {
    if (const std::optional<double> scanned = ScanTimeConstant(data)) {
      const double tau = *scanned;
      summary.time_constant_estimate_s = tau;
      const double per_tau = tau / data.Ts();
      if (per_tau < kMinSamplesPerTimeConstant) {
        warnings.push_back(fmt::format(
            "only {:.2g} samples per time constant (tau about {:.3g} s, Ts {:.3g} s), too few "
            "to fit a model reliably: sample faster",
            per_tau, tau, data.Ts()));
      } else if (tau > summary.duration_s) {
        warnings.push_back(fmt::format(
            "the output does not settle within the record (a first-order estimate of its time "
            "constant, {:.3g} s, exceeds the record's {:.3g} s): a very slow or integrating "
            "plant, or a record too short",
            tau, summary.duration_s));
      } else if (per_tau > kMaxSamplesPerTimeConstant) {
        warnings.push_back(fmt::format(
            "about {:.0f} samples per time constant (tau about {:.3g} s, Ts {:.3g} s): the data "
            "is heavily oversampled and decimating it would help",
            per_tau, tau, data.Ts()));
      }
    }
  }

  if (!input_constant && !output_constant) {
    summary.features = DetectFeatures(data);
    AddFeatureWarnings(data, summary.features, &warnings);
  }

  if (data.Ts() >= 1.0 && AllIntegers(data.time())) {
    warnings.push_back(fmt::format(
        "sample time {:.6g} s looks implausible; is the time column in milliseconds or sample "
        "numbers?",
        data.Ts()));
  }
  return summary;
}

void ThrowIfUnidentifiable(const DataSummary& summary) {
  if (summary.saturated_share > kMaxSaturatedShare) {
    throw InvalidInput(fmt::format(
        "the output sits at its limit in {:.0f} % of the samples: a record saturated for most of "
        "its length cannot be identified; record again with a smaller input amplitude",
        100.0 * summary.saturated_share));
  }
}

}  // namespace identune::ident
