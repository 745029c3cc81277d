#include "identune/ident/process_fit.h"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <numeric>
#include <span>
#include <string>
#include <thread>
#include <tuple>
#include <type_traits>
#include <utility>

#include "fit_structure.h"
#include "identune/analysis/discretization.h"
#include "identune/analysis/error.h"
#include "identune/analysis/simulation.h"
#include "identune/ident/data_features.h"
#include "model_structures.h"

namespace identune::ident {
namespace {

// An integrating model reads the output's motion: a record whose output stays within its
// own sample-to-sample scatter (rms of the first difference, noise and motion together)
// holds no ramp to estimate K and u0 from. The output must move over the record by more
// than kMinMotionOverScatter times that scatter (a ramp of n samples moves n times it).
constexpr double kMinMotionOverScatter = 10.0;
void RequireMotion(const IoData& data, std::size_t count, std::size_t e,
                   const analysis::ProcessStructure& structure) {
  const auto y = std::span<const double>(data.y()).first(count);
  const auto [lo, hi] = std::minmax_element(y.begin(), y.end());
  double scatter = 0.0;
  for (std::size_t k = 1; k < y.size(); ++k) scatter += (y[k] - y[k - 1]) * (y[k] - y[k - 1]);
  scatter = std::sqrt(scatter / static_cast<double>(y.size() - 1));
  if (!(*hi - *lo > kMinMotionOverScatter * scatter)) {
    throw InvalidInput(fmt::format(
        "experiment {}: the output moves {:.3g} over the estimation record, less than {} times "
        "its sample-to-sample scatter {:.3g}: too little motion to fit the integrating "
        "structure {} (ProcessFitOptions::structure)",
        e + 1, *hi - *lo, kMinMotionOverScatter, scatter, structure.Code()));
  }
}

// Estimation samples below the zone's lower threshold, above its upper one, and inside.
struct Beyond {
  std::size_t below = 0;
  std::size_t above = 0;
  std::size_t inside = 0;

  /// Fewer than kMinHoldSamples beyond a threshold: that side is not seen.
  bool OneSideUnseen() const { return below < kMinHoldSamples || above < kMinHoldSamples; }
  /// "3 estimation samples": the thinner side's count, and that side.
  std::string Thinner() const {
    const std::size_t n = std::min(below, above);
    return fmt::format("{} estimation sample{}", n, n == 1 ? "" : "s");
  }
  const char* ThinSide() const { return below < above ? "below" : "above"; }
};
Beyond SamplesBeyond(const std::vector<IoData>& experiments, std::optional<std::size_t> samples,
                     const analysis::InputMap& map) {
  const analysis::DeadZone& zone = *map.deadzone;
  Beyond beyond;
  std::size_t total = 0;
  for (const IoData& data : experiments) {
    const std::size_t count = std::min(samples.value_or(data.size()), data.size());
    total += count;
    for (std::size_t k = 0; k < count; ++k) {
      const double w = data.u()[k] - map.offset;
      beyond.below += w < zone.lower ? 1 : 0;
      beyond.above += w > zone.upper ? 1 : 0;
    }
  }
  beyond.inside = total - beyond.below - beyond.above;
  return beyond;
}

// A second start of a dead-zone fit (not behind an integrator): the linear structure fitted
// on the input mapped through the zone that the held levels of the first record show
// (data_features.h), when they show one. The plain linear fit is distorted by the zone (its
// lag stretched to explain motion that starts late, its gain lowered), and a start from it
// can stay in that basin. The detector only proposes a start; the fit decides (FitDeadZone
// keeps the better of the two). Empty when nothing is shown or the fit has no model.
std::optional<ProcessFit> MappedLinearSeed(const std::vector<IoData>& experiments,
                                           const ProcessFitOptions& options,
                                           const FitRequest& request) {
  if (options.structure.integrator) return std::nullopt;
  const DeadZoneEvidence zone = DetectFeatures(experiments.front()).dead_zone;
  if (!zone.shown || (!zone.lower && !zone.upper)) return std::nullopt;
  const double upper = std::max(0.0, zone.upper.value_or(-*zone.lower));
  const double lower = std::min(0.0, zone.lower.value_or(-*zone.upper));
  const analysis::InputMap map{0.0, analysis::DeadZone{lower, upper}};
  std::vector<IoData> mapped;
  mapped.reserve(experiments.size());
  for (const IoData& data : experiments) {
    std::vector<double> v;
    v.reserve(data.size());
    for (const double u : data.u()) v.push_back(map(u));
    if (std::all_of(v.begin(), v.end(), [&](double x) { return x == v.front(); })) {
      return std::nullopt;  // the zone covers the record: nothing to fit
    }
    mapped.push_back(IoData::FromSamples(v, data.y(), data.Ts()));
  }
  ProcessFitOptions linear_options = options;
  linear_options.deadzone = DeadZoneFit::kNone;
  try {
    ProcessFit fit = FitProcessModel(mapped, linear_options, {request.estimation_samples, nullptr});
    if (fit.IsSolutionUsable()) return fit;
  } catch (const InvalidInput&) {
    // The mapped record identifies nothing: no second start.
  }
  return std::nullopt;
}

// The dead-zone fit of process_fit.h: from the linear fit of the same structure, asymmetric
// unless the data reach one side only, then symmetric with the assumption recorded.
ProcessFit FitDeadZone(const std::vector<IoData>& experiments, const ProcessFitOptions& options,
                       const FitRequest& request) {
  ProcessFit linear_fit;
  const ProcessFit* linear = request.seed;
  if (linear == nullptr) {
    ProcessFitOptions linear_options = options;
    linear_options.deadzone = DeadZoneFit::kNone;
    linear_fit = FitProcessModel(experiments, linear_options, {request.estimation_samples, nullptr});
    if (!linear_fit.IsSolutionUsable()) return linear_fit;
    linear = &linear_fit;
  }
  const auto [u_min, u_max] = fitting::InputRange(experiments, request.estimation_samples);
  const std::optional<ProcessFit> mapped = MappedLinearSeed(experiments, options, request);
  // The zone lies about 0, or about an integrator's input offset u0.
  const double centre = linear->model->input().offset;
  // Behind an integrator the zone is symmetric about u0 by definition: dz(u - u0) with
  // thresholds c_lo, c_hi is the zone [u0 + c_lo, u0 + c_hi] of u, two edges for three
  // numbers, and the plant holds still anywhere inside it; its centre is u0.
  const bool integrating = options.structure.integrator;
  bool symmetric = options.deadzone == DeadZoneFit::kSymmetric || integrating;
  std::string why_symmetric;
  if (!symmetric && (u_min >= centre || u_max <= centre)) {
    symmetric = true;
    why_symmetric = fmt::format("the estimation input [{:.4g}, {:.4g}] never goes {} {:.4g}",
                                u_min, u_max, u_min >= centre ? "below" : "above", centre);
  }
  // A pre-record level estimated inside the zone is the same start as rest, and nothing in
  // the data tells the two apart (dz is zero there: the level's column of the Jacobian
  // vanishes). Such experiments are refitted from rest, from a copy of the linear fit.
  ProcessFit from_rest;
  auto fit_zone_from = [&](const ProcessFit* seed, bool symmetric_zone) {
    ProcessFit zone_fit = fitting::FitBehindDeadZone(
        experiments, options, {request.estimation_samples, seed}, symmetric_zone);
    if (!zone_fit.model) return zone_fit;
    const analysis::DeadZone& zone = *zone_fit.model->input().deadzone;
    bool inside = false;
    from_rest = *seed;
    for (std::size_t e = 0; e < zone_fit.experiments.size(); ++e) {
      const ExperimentFit& x = zone_fit.experiments[e];
      if (x.initial == InitialCondition::kEstimate && x.initial_input_level >= zone.lower &&
          x.initial_input_level <= zone.upper) {
        inside = true;
        from_rest.experiments[e].initial = InitialCondition::kRest;
        from_rest.experiments[e].initial_input_level = 0.0;
      }
    }
    if (!inside) return zone_fit;
    ProcessFit refit = fitting::FitBehindDeadZone(
        experiments, options, {request.estimation_samples, &from_rest}, symmetric_zone);
    refit.initial_condition_note +=
        ": an estimated pre-record level inside the dead zone is rest, so rest is used";
    return refit;
  };
  // From the plain linear fit, and from the one on the mapped input when there is one: the
  // lower SSR wins.
  auto fit_zone = [&](bool symmetric_zone) {
    ProcessFit best = fit_zone_from(linear, symmetric_zone);
    if (!mapped) return best;
    ProcessFit other = fit_zone_from(&*mapped, symmetric_zone);
    if (other.model && (!best.model || other.sum_squared_residuals < best.sum_squared_residuals)) {
      other.initial_condition_note +=
          "; started from a linear fit on the input mapped through "
          "the dead zone the held levels show";
      return other;
    }
    return best;
  };
  ProcessFit fit = fit_zone(symmetric);
  if (!fit.model) return fit;
  Beyond beyond = SamplesBeyond(experiments, request.estimation_samples, fit.model->input());
  if (!symmetric && beyond.OneSideUnseen()) {
    const analysis::DeadZone asymmetric = *fit.model->input().deadzone;
    why_symmetric = fmt::format(
        "the asymmetric fit [{:.4g}, {:.4g}] leaves {} {} it (fewer than {})", asymmetric.lower,
        asymmetric.upper, beyond.Thinner(), beyond.ThinSide(), kMinHoldSamples);
    symmetric = true;
    fit = fit_zone(symmetric);
    if (!fit.model) return fit;
    beyond = SamplesBeyond(experiments, request.estimation_samples, fit.model->input());
  }
  analysis::DeadZone zone = *fit.model->input().deadzone;
  if (beyond.below == 0 && beyond.above == 0) {
    throw InvalidInput(fmt::format(
        "the fitted dead zone [{:.4g}, {:.4g}] covers the whole estimation input range "
        "[{:.4g}, {:.4g}]: the data never leave it, so nothing identifies the plant; record "
        "with larger inputs",
        zone.lower, zone.upper, u_min, u_max));
  }
  if (beyond.inside == 0 && (beyond.below == 0 || beyond.above == 0)) {
    // Every sample on one side: K (u - c_hi) + offset, c_hi trades with the offset.
    throw InvalidInput(fmt::format(
        "the estimation input [{:.4g}, {:.4g}] never enters a dead zone (the fit put it at "
        "[{:.4g}, {:.4g}], every sample {} it): a threshold that the data do not reach trades "
        "with the output offset and cannot be estimated; fit without a dead zone",
        u_min, u_max, zone.lower, zone.upper, beyond.below == 0 ? "above" : "below"));
  }
  zone.assumed_symmetric = symmetric && beyond.OneSideUnseen();
  if (zone.assumed_symmetric && why_symmetric.empty()) {
    why_symmetric = fmt::format("only {} lie {} the zone", beyond.Thinner(), beyond.ThinSide());
  }
  fit.model = fit.model->WithInput(analysis::InputMap{fit.model->input().offset, zone});
  if (zone.assumed_symmetric) {
    fit.deadzone_note = fmt::format(
        "dead zone [{:.4g}, {:.4g}]: {}, so the {} threshold is not seen and the zone is "
        "assumed symmetric (c_lo = -c_hi)",
        zone.lower, zone.upper, why_symmetric, beyond.below < beyond.above ? "lower" : "upper");
  } else {
    fit.deadzone_note = fmt::format(
        "dead zone [{:.4g}, {:.4g}]{}: {} estimation samples below it, {} above", zone.lower,
        zone.upper,
        integrating ? fmt::format(" about u0 {:.4g} (its centre)", fit.model->input().offset)
        : options.deadzone == DeadZoneFit::kSymmetric ? ", symmetric as asked"
        : symmetric ? fmt::format(", symmetric: {}", why_symmetric)
                    : "",
        beyond.below, beyond.above);
  }
  return fit;
}

}  // namespace

bool ProcessFitOptions::IsValid(std::string* why) const {
  auto fail = [&](std::string message) {
    if (why != nullptr) *why = std::move(message);
    return false;
  };
  if (std::string invalid; !structure.IsValid(&invalid)) {
    return fail("ProcessFitOptions::structure: " + invalid);
  }
  if (!structures::IsRegistered(structure)) {
    return fail(fmt::format("ProcessFitOptions::structure: {} has no fit", structure.Code()));
  }
  if (max_delay_s && !(std::isfinite(*max_delay_s) && *max_delay_s >= 0.0)) {
    return fail(fmt::format("max delay {} s is not finite and >= 0", *max_delay_s));
  }
  if (!(std::isfinite(loss_scale) && loss_scale > 0.0)) {
    return fail(fmt::format("robust loss scale {} is not positive", loss_scale));
  }
  if (max_iterations < 1) return fail(fmt::format("max iterations {} is below 1", max_iterations));
  if (num_threads < 1) return fail(fmt::format("num_threads {} is below 1", num_threads));
  return true;
}

std::string_view ToString(FitTermination termination) {
  switch (termination) {
    case FitTermination::kConvergence:
      return "CONVERGENCE";
    case FitTermination::kNoConvergence:
      return "NO_CONVERGENCE";
    case FitTermination::kFailure:
      return "FAILURE";
    case FitTermination::kNoStart:
      return "NO_START";
  }
  return "FAILURE";
}

bool ProcessFit::IsSolutionUsable() const {
  return termination == FitTermination::kConvergence ||
         termination == FitTermination::kNoConvergence;
}

std::string ProcessFit::BriefReport() const {
  if (!model) return fmt::format("no model: {}: {}", ToString(termination), message);
  return fmt::format("{}: {} after {} iterations, SSR {:.6g} over {} samples; {}",
                     model->structure().Code(), ToString(termination), iterations, sum_squared_residuals,
                     estimation_samples, initial_condition_note);
}

ProcessFit FitProcessModel(const std::vector<IoData>& experiments,
                           const ProcessFitOptions& options, const FitRequest& request) {
  ThrowIfInvalid(options);
  if (experiments.empty()) throw InvalidInput("no experiments to fit");
  if (request.estimation_samples && *request.estimation_samples < IoData::kMinSamples) {
    throw InvalidInput(fmt::format("estimation samples {} are fewer than {}",
                                   *request.estimation_samples, IoData::kMinSamples));
  }
  if (const ProcessFit* seed = request.seed;
      seed != nullptr && options.deadzone != DeadZoneFit::kNone) {
    if (!seed->model) throw InvalidInput("the seed fit has no model");
    if (seed->model->structure() != options.structure || seed->model->input().deadzone) {
      throw InvalidInput(fmt::format(
          "a fit of {} behind a dead zone starts from a linear {} fit, not from a {} fit{}",
          options.structure.Code(), options.structure.Code(), seed->model->structure().Code(),
          seed->model->input().deadzone ? " with a dead zone" : ""));
    }
  } else if (seed != nullptr) {
    if (!seed->model) throw InvalidInput("the seed fit has no model");
    const std::optional<analysis::ProcessStructure> wanted = options.structure.Seed();
    if (!wanted || seed->model->structure() != *wanted) {
      throw InvalidInput(fmt::format(
          "a seed of order {} cannot start a fit of order {}: a {} fit starts from {}, not "
          "from a {} fit",
          seed->model->order(), options.structure.order(), options.structure.Code(),
          wanted ? "a " + wanted->Code() + " fit" : std::string("the deadtime scan"),
          seed->model->structure().Code()));
    }
  }
  for (std::size_t e = 0; e < experiments.size(); ++e) {
    const IoData& data = experiments[e];
    if (std::abs(data.Ts() - experiments.front().Ts()) > 1e-9 * experiments.front().Ts()) {
      throw InvalidInput(
          fmt::format("experiment {} has Ts {} s, experiment 1 {} s; resample to one Ts", e + 1,
                      data.Ts(), experiments.front().Ts()));
    }
    const auto [lo, hi] = std::minmax_element(data.u().begin(), data.u().end());
    if (*lo == *hi) {
      throw InvalidInput(fmt::format(
          "experiment {}: the input never changes ({}): nothing to identify", e + 1, *lo));
    }
    if (request.seed != nullptr && request.seed->experiments.size() != experiments.size()) {
      throw InvalidInput("the seed fit has a different number of experiments");
    }
    if (options.structure.integrator) {
      const std::size_t count =
          std::min(request.estimation_samples.value_or(data.size()), data.size());
      RequireMotion(data, count, e, options.structure);
    }
  }
  if (options.deadzone != DeadZoneFit::kNone) return FitDeadZone(experiments, options, request);
  return structures::WithStructure<ProcessFit>(options.structure, [&](auto structure) {
    return fitting::FitStructure<decltype(structure)>(experiments, options, request);
  });
}

std::vector<std::string> ProcessParameterNames() {
  // Each name once, in the registry's order, each structure's own, then behind a dead zone.
  std::vector<std::string_view> names;
  auto add = [&names](const auto& own) {
    for (const std::string_view name : own) {
      if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
    }
  };
  [&]<typename... S>(std::tuple<S...>*) {
    (add(S::kNames), ...);
    (add(structures::WithDeadZone<S, false>::kNames), ...);
  }(static_cast<structures::Registry*>(nullptr));
  auto rank = [](std::string_view name) {
    return std::find(structures::kParameterOrder.begin(), structures::kParameterOrder.end(), name) -
           structures::kParameterOrder.begin();
  };
  std::stable_sort(names.begin(), names.end(),
                   [&](std::string_view x, std::string_view y) { return rank(x) < rank(y); });
  return {names.begin(), names.end()};
}

std::vector<double> SimulateFit(const ProcessFit& fit, std::size_t experiment, const IoData& data) {
  if (!fit.model) {
    throw InvalidInput(fmt::format("the fit has no model to simulate ({})", ToString(fit.termination)));
  }
  if (experiment >= fit.experiments.size()) {
    throw InvalidInput(fmt::format("experiment {} is not in the fit ({} experiments)",
                                   experiment + 1, fit.experiments.size()));
  }
  const analysis::SampledPlant plant(fit.model->ToTransferFunction(), data.Ts());
  const ExperimentFit& e = fit.experiments[experiment];
  // The linear part is driven by v = InputMap(u); the identity map leaves u as recorded.
  const analysis::InputMap& map = fit.model->input();
  std::vector<double> v;
  if (!map.IsIdentity()) {
    v.reserve(data.size());
    for (const double u : data.u()) v.push_back(map(u));
  }
  analysis::InitialState start;
  start.u_before = map.IsIdentity() ? e.initial_input_level : map(e.initial_input_level);
  if (fit.model->integrating()) {
    // At rest (process_fit.h): x = 0 with the pre-record input u0, v = 0.
    start.x = Eigen::VectorXd::Zero(plant.state_dimension());
  } else {
    start.x = analysis::SteadyState(plant, start.u_before);
  }
  std::vector<double> y =
      analysis::Simulate(plant, map.IsIdentity() ? std::span<const double>(data.u()) : v, start);
  for (double& v : y) v += e.output_offset;
  return y;
}

}  // namespace identune::ident
