#include "identune/ident/model_comparison.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <span>
#include <string>

#include "identune/analysis/error.h"
#include "identune/ident/data_features.h"
#include "identune/ident/fit_metrics.h"
#include "identune/ident/selection_rule.h"

namespace identune::ident {
namespace {

constexpr int kResidualLags = 25;
// Screening (model_comparison.h).
constexpr std::size_t kScreenSamples = 5000;
constexpr std::size_t kScreenFactor = 4;
constexpr double kScreenMseRatio = 1.5;
constexpr double kScreenMinGain = 0.01;
constexpr const char* kRefusal = "the data do not identify it: ";
constexpr double kFamilyRatio = 100.0;
constexpr double kZoneRatio = 1000.0;
constexpr int kZeroEvidenceLags = 5;

// Samples [begin[e], end[e]) of every experiment, measured and simulated, end to end.
struct Pooled {
  std::vector<double> measured, model;
};
Pooled Pool(const std::vector<std::vector<double>>& simulated,
            const std::vector<IoData>& experiments, const std::vector<std::size_t>& begin,
            const std::vector<std::size_t>& end) {
  Pooled pooled;
  for (std::size_t e = 0; e < experiments.size(); ++e) {
    const auto from = static_cast<std::ptrdiff_t>(begin[e]),
               to = static_cast<std::ptrdiff_t>(end[e]);
    const auto& y = experiments[e].y();
    pooled.measured.insert(pooled.measured.end(), y.begin() + from, y.begin() + to);
    pooled.model.insert(pooled.model.end(), simulated[e].begin() + from, simulated[e].begin() + to);
  }
  return pooled;
}

std::vector<std::size_t> Sizes(const std::vector<IoData>& experiments) {
  std::vector<std::size_t> sizes;
  sizes.reserve(experiments.size());
  for (const IoData& d : experiments) sizes.push_back(d.size());
  return sizes;
}

// An input u with map(u) = v (a non-integrating model's map: a dead zone or the identity):
// beyond the zone on v's side, 0 for v = 0.
double LevelFor(const analysis::InputMap& map, double v) {
  if (!map.deadzone || v == 0.0) return map.offset + v;
  return map.offset + v + (v > 0.0 ? map.deadzone->upper : map.deadzone->lower);
}

// Offset and initial level of a validation experiment with the dynamics of `fit` fixed.
// Both enter linearly, so two simulations and a 2x2 least-squares solve find them.
// An integrating model starts at rest (pre-record input u0): its offset alone is fitted.
ExperimentFit FitStart(const ProcessFit& fit, const IoData& data) {
  ProcessFit probe = fit;
  probe.experiments.assign(1, ExperimentFit{});
  if (fit.model->integrating()) {
    ExperimentFit start;
    start.initial_input_level = fit.model->input().offset;
    start.initial = InitialCondition::kRest;
    probe.experiments[0] = start;
    const std::vector<double> from_rest = SimulateFit(probe, 0, data);
    double sum = 0.0;
    for (std::size_t k = 0; k < data.size(); ++k) sum += data.y()[k] - from_rest[k];
    start.output_offset = sum / static_cast<double>(data.size());
    return start;
  }
  // y = G u_record (from rest) + v_pre * s(k) + offset, s = response to the pre-record
  // level alone (v_pre = 1), which is linear in (v_pre, offset). Behind a dead zone the
  // level is the input that gives v_pre (LevelFor).
  const std::vector<double> from_rest = SimulateFit(probe, 0, data);
  probe.experiments[0].initial_input_level = LevelFor(fit.model->input(), 1.0);
  const std::vector<double> with_level = SimulateFit(probe, 0, data);
  double s_s = 0, s_1 = 0, one = 0, s_r = 0, r_1 = 0;
  for (std::size_t k = 0; k < data.size(); ++k) {
    const double s = with_level[k] - from_rest[k];
    const double r = data.y()[k] - from_rest[k];
    s_s += s * s;
    s_1 += s;
    one += 1.0;
    s_r += s * r;
    r_1 += r;
  }
  const double det = s_s * one - s_1 * s_1;
  ExperimentFit start;
  if (std::abs(det) > 1e-12 * s_s * one) {
    start.initial_input_level = LevelFor(fit.model->input(), (one * s_r - s_1 * r_1) / det);
    start.output_offset = (s_s * r_1 - s_1 * s_r) / det;
  } else {
    start.output_offset = r_1 / one;
  }
  return start;
}

// A fit's mean squared (plain) residual on its estimation samples; +inf without a model.
double EstimationMse(const ProcessFit& fit) {
  return fit.model && fit.estimation_samples > 0
             ? fit.sum_squared_residuals / static_cast<double>(fit.estimation_samples)
             : std::numeric_limits<double>::infinity();
}

// The candidates of options.structures x options.deadzones (those `wanted` accepts; all
// when it is empty) fitted on the first `estimation` samples of each record (unset: all),
// in that order. Every structure's linear fit is the seed of the structures above it and
// of its own dead-zone fits; it is listed when options.deadzones holds kNone. A candidate
// that refuses the data (with options.screen any: an integrator on an output that does not
// move; else a dead zone beside the linear candidates: one the data never enter or leave)
// is not listed but added to `refused`.
std::vector<ModelAssessment> FitCandidates(
    const std::vector<IoData>& experiments, const ComparisonOptions& options,
    std::optional<std::size_t> estimation,
    const std::function<bool(const analysis::ProcessStructure&, DeadZoneFit)>& wanted,
    std::vector<ScreenedOut>& refused) {
  auto is_wanted = [&](const analysis::ProcessStructure& structure, DeadZoneFit form) {
    return !wanted || wanted(structure, form);
  };
  auto leave_out = [&](const analysis::ProcessStructure& structure, DeadZoneFit form,
                       const std::string& why) {
    for (const ScreenedOut& out : refused) {
      if (out.structure == structure && out.deadzone == form) return;
    }
    ModelAssessment probe;
    probe.structure = structure;
    probe.deadzone = form;
    refused.push_back({CandidateLabel(probe), structure, form, why});
  };
  auto refuse = [&](const analysis::ProcessStructure& structure, DeadZoneFit form,
                    const std::string& why) { leave_out(structure, form, kRefusal + why); };
  // This pass's refusal of `structure` behind `form`, if any (a copy: `refused` grows).
  const std::size_t refused_before = refused.size();
  auto refusal_of = [&](const analysis::ProcessStructure& structure,
                        DeadZoneFit form) -> std::optional<ScreenedOut> {
    for (std::size_t i = refused_before; i < refused.size(); ++i) {
      if (refused[i].structure == structure && refused[i].deadzone == form) return refused[i];
    }
    return std::nullopt;
  };
  // The lowest screening MSE of the linear fits so far, and whose.
  double best_mse = std::numeric_limits<double>::infinity();
  std::string best_code;
  // Capacity reserved: the seeds' addresses stay valid.
  std::vector<ProcessFit> linear;
  linear.reserve(options.structures.size());
  const bool lists_linear = std::find(options.deadzones.begin(), options.deadzones.end(),
                                      DeadZoneFit::kNone) != options.deadzones.end();
  std::vector<ModelAssessment> candidates;
  for (std::size_t s = 0; s < options.structures.size(); ++s) {
    const analysis::ProcessStructure& structure = options.structures[s];
    bool any = false;
    for (const DeadZoneFit form : options.deadzones) any = any || is_wanted(structure, form);
    if (!any) {
      linear.emplace_back();  // no model: seeds nothing
      continue;
    }
    if (options.screen) {
      // A family is not continued past a lower order that fits kFamilyRatio times worse than
      // the best linear candidate so far (an integrator on a plant that settles: a further
      // lag cannot make up orders of magnitude), nor past one it left out.
      std::optional<std::string> why;
      for (std::size_t earlier = 0; earlier < s && !why; ++earlier) {
        if (options.structures[earlier] != structure.Seed()) continue;
        const ProcessFit& lower = linear[earlier];
        const std::optional<ScreenedOut> out =
            refusal_of(options.structures[earlier], DeadZoneFit::kNone);
        if (out) {
          why = out->reason.starts_with("as ")
                    ? out->reason
                    : fmt::format("as its lower order {}: {}", out->label, out->reason);
        } else if (const double mse = EstimationMse(lower); std::isfinite(mse)) {
          if (mse > kFamilyRatio * best_mse) {
            why = fmt::format(
                "its family's lower order {} fits {:.3g} times worse than {} (MSE): a further "
                "lag cannot make that up",
                options.structures[earlier].Code(), mse / best_mse, best_code);
          }
        }
      }
      if (why) {
        for (const DeadZoneFit form : options.deadzones) leave_out(structure, form, *why);
        linear.emplace_back();
        continue;
      }
    }
    ProcessFitOptions fit_options = options.fit;
    fit_options.structure = structure;
    FitRequest request;
    request.estimation_samples = estimation;
    // The fit of this structure's seed, when it came earlier and converged.
    for (std::size_t earlier = 0; earlier < s; ++earlier) {
      if (options.structures[earlier] == structure.Seed() && linear[earlier].model &&
          linear[earlier].termination == FitTermination::kConvergence) {
        request.seed = &linear[earlier];
      }
    }
    try {
      linear.push_back(FitProcessModel(experiments, fit_options, request));
    } catch (const InvalidInput& e) {
      if (!options.screen) throw;
      linear.emplace_back();
      for (const DeadZoneFit form : options.deadzones) refuse(structure, form, e.what());
      continue;
    }
    if (const double mse = EstimationMse(linear.back()); mse < best_mse) {
      best_mse = mse;
      best_code = structure.Code();
    }
    for (const DeadZoneFit form : options.deadzones) {
      if (!is_wanted(structure, form)) continue;
      if (const double mse = EstimationMse(linear.back());
          options.screen && form != DeadZoneFit::kNone && std::isfinite(mse)) {
        // A zone lowers the MSE of a structure by a large factor (the real motor's: about
        // 90), never by kZoneRatio: not behind a structure that fits that much worse than the
        // best linear candidate.
        if (mse > kZoneRatio * best_mse) {
          leave_out(structure, form,
                    fmt::format("its linear fit is {:.3g} times worse than {} (MSE): a dead "
                                "zone cannot make that up",
                                mse / best_mse, best_code));
          continue;
        }
      }
      if (options.screen && form != DeadZoneFit::kNone && structure.Seed()) {
        // The data that refused the zone of the family's lower order refuse this one's.
        if (const std::optional<ScreenedOut> out = refusal_of(*structure.Seed(), form)) {
          leave_out(structure, form,
                    out->reason.starts_with("as ")
                        ? out->reason
                        : fmt::format("as {}: {}", out->label, out->reason));
          continue;
        }
      }
      ModelAssessment assessment;
      assessment.structure = structure;
      assessment.deadzone = form;
      if (form == DeadZoneFit::kNone) {
        assessment.fit = linear.back();
      } else {
        ProcessFitOptions zone_options = fit_options;
        zone_options.deadzone = form;
        FitRequest from_linear = request;
        from_linear.seed = linear.back().model ? &linear.back() : nullptr;
        try {
          assessment.fit = FitProcessModel(experiments, zone_options, from_linear);
        } catch (const InvalidInput& e) {
          // Asked for explicitly (no linear candidate), the refusal is the answer; beside the
          // linear candidates the candidate is left out, with the refusal as its reason.
          if (!lists_linear) throw;
          refuse(structure, form, e.what());
          continue;
        }
      }
      candidates.push_back(std::move(assessment));
    }
  }
  return candidates;
}

// The screening rule (model_comparison.h): which of the screened candidates cannot win
// on the whole record, and why. A candidate's screening MSE is its SSR over its
// estimation samples.
std::vector<ScreenedOut> ScreenOut(const std::vector<ModelAssessment>& screened,
                                   const std::vector<ScreenedOut>& already) {
  auto mse = [](const ModelAssessment& m) { return EstimationMse(m.fit); };
  double best = std::numeric_limits<double>::infinity();
  std::string best_label;
  for (const ModelAssessment& m : screened) {
    if (mse(m) < best) {
      best = mse(m);
      best_label = CandidateLabel(m);
    }
  }
  std::vector<ScreenedOut> out;
  for (const ModelAssessment& m : screened) {
    const bool refused = std::any_of(already.begin(), already.end(), [&](const ScreenedOut& o) {
      return o.structure == m.structure && o.deadzone == m.deadzone;
    });
    if (refused) continue;
    const std::string label = CandidateLabel(m);
    if (!m.fit.model) {
      out.push_back({label, m.structure, m.deadzone,
                     "no model on the screening problem (" + m.fit.message + ")"});
      continue;
    }
    if (mse(m) > kScreenMseRatio * best) {
      out.push_back(
          {label, m.structure, m.deadzone,
           fmt::format("its screening MSE is {:.3g} times that of {}", mse(m) / best, best_label)});
      continue;
    }
    // The simpler candidate it extends: its linear form, else its seed structure's.
    const ModelAssessment* parent = nullptr;
    for (const ModelAssessment& n : screened) {
      const bool linear_form = m.deadzone != DeadZoneFit::kNone &&
                               n.deadzone == DeadZoneFit::kNone && n.structure == m.structure;
      const bool seed_form =
          m.deadzone == n.deadzone && m.structure.Seed() && *m.structure.Seed() == n.structure;
      if (n.fit.model && (linear_form || (seed_form && parent == nullptr))) parent = &n;
    }
    if (parent != nullptr && mse(m) > (1.0 - kScreenMinGain) * mse(*parent)) {
      out.push_back(
          {label, m.structure, m.deadzone,
           fmt::format("on the screening problem its MSE is {:.2f} % below that of {}, which is "
                       "simpler: it cannot clearly beat it (the rule asks for 2 %)",
                       100.0 * (1.0 - mse(m) / mse(*parent)), CandidateLabel(*parent))});
    }
  }
  return out;
}

}  // namespace

ComparisonOptions AutoCandidates(const std::vector<IoData>& experiments, ComparisonOptions base,
                                 std::optional<std::size_t> estimation_samples) {
  base.structures = {{1, false, false}, {2, false, false}, {3, false, false},
                     {0, false, true},  {1, false, true},  {2, false, true}};
  double reach = 0.0;
  for (const IoData& d : experiments) {
    const std::size_t n = std::min(estimation_samples.value_or(d.size()), d.size());
    for (std::size_t k = 0; k < n; ++k) reach = std::max(reach, std::abs(d.u()[k]));
  }
  std::size_t inside = 0, beyond = 0;
  for (const IoData& d : experiments) {
    const std::size_t n = std::min(estimation_samples.value_or(d.size()), d.size());
    for (std::size_t k = 0; k < n; ++k) {
      const double magnitude = std::abs(d.u()[k]);
      inside += magnitude <= 0.2 * reach ? 1 : 0;
      beyond += magnitude >= 0.4 * reach ? 1 : 0;
    }
  }
  const bool zone = reach > 0.0 && inside >= kMinHoldSamples && beyond >= kMinHoldSamples;
  base.deadzones = zone ? std::vector<DeadZoneFit>{DeadZoneFit::kNone, DeadZoneFit::kAsymmetric}
                        : std::vector<DeadZoneFit>{DeadZoneFit::kNone};
  base.screen = true;
  return base;
}

std::string CandidateLabel(const ModelAssessment& m) {
  return m.deadzone == DeadZoneFit::kNone ? m.structure.Code() : m.structure.Code() + "+DZ";
}

const char* const kSelectionRule =
    "The recommended model is the simplest candidate (fewest free parameters: dynamics, "
    "deadtime, offsets, estimated initial levels) that no candidate with as many or more "
    "parameters clearly beats. A candidate clearly beats another when its BIC on the "
    "estimation data is lower by more than 10, and on the validation data its mean squared "
    "error is lower by more than 2 % with N_v ln(MSE ratio) > 10 (N_v validation samples); "
    "without validation data the BIC and an estimation MSE more than 2 % lower decide. "
    "Fits that did not converge are neither recommended nor beat another, unless no fit "
    "converged: then every fit with a model competes, and a warning says so.";

bool ComparisonOptions::IsValid(std::string* why) const {
  auto fail = [&](std::string message) {
    if (why != nullptr) *why = std::move(message);
    return false;
  };
  if (structures.empty()) return fail("ComparisonOptions::structures is empty: nothing to fit");
  for (std::size_t i = 0; i < structures.size(); ++i) {
    if (std::string invalid; !structures[i].IsValid(&invalid)) {
      return fail("ComparisonOptions::structures: " + invalid);
    }
    for (std::size_t j = 0; j < i; ++j) {
      const std::optional<analysis::ProcessStructure> seed = structures[j].Seed();
      if (structures[j] == structures[i] || (seed && *seed == structures[i])) {
        return fail(fmt::format(
            "ComparisonOptions::structures lists {} after {}: orders must be increasing, each once",
            structures[i].Code(), structures[j].Code()));
      }
    }
  }
  if (deadzones.empty()) return fail("ComparisonOptions::deadzones is empty: nothing to fit");
  for (std::size_t i = 0; i < deadzones.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (deadzones[i] == deadzones[j]) {
        return fail("ComparisonOptions::deadzones lists a form twice");
      }
    }
  }
  if (fit.deadzone != DeadZoneFit::kNone) {
    return fail("ComparisonOptions::fit.deadzone is set per fit from ::deadzones: leave it kNone");
  }
  if (!(validation_fraction >= 0.0 && validation_fraction <= 0.9)) {
    return fail(fmt::format("validation fraction {} is not in [0, 0.9]", validation_fraction));
  }
  return fit.IsValid(why);
}

Comparison FitAndCompare(const std::vector<IoData>& experiments, const ComparisonOptions& options,
                         const std::vector<IoData>& validation) {
  ThrowIfInvalid(options);
  if (experiments.empty()) throw InvalidInput("no experiments to fit");

  // Estimation heads: with validation experiments, the whole records.
  const bool held_out = validation.empty() && options.validation_fraction > 0.0;
  std::size_t shortest = experiments.front().size();
  for (const IoData& d : experiments) shortest = std::min(shortest, d.size());
  const auto head = held_out
                        ? static_cast<std::size_t>(std::llround(
                              static_cast<double>(shortest) * (1.0 - options.validation_fraction)))
                        : shortest;
  Comparison comparison;
  std::vector<std::size_t> first(experiments.size());
  for (std::size_t e = 0; e < experiments.size(); ++e) {
    const std::size_t count = held_out ? head : experiments[e].size();
    first[e] = count;
    comparison.estimation_samples += count;
    comparison.validation_samples += experiments[e].size() - count;
  }
  if (!validation.empty()) {
    comparison.validation_samples = 0;
    for (const IoData& d : validation) comparison.validation_samples += d.size();
  }

  const std::optional<std::size_t> estimation =
      held_out ? std::optional<std::size_t>(head) : std::nullopt;
  std::vector<ModelAssessment> candidates;
  if (options.screen && head > kScreenFactor * kScreenSamples) {
    // The screening problem: every candidate on the first kScreenSamples of each record.
    const std::vector<ModelAssessment> screened =
        FitCandidates(experiments, options, kScreenSamples, {}, comparison.screened_out);
    std::vector<std::pair<analysis::ProcessStructure, DeadZoneFit>> kept;
    for (const ScreenedOut& out : ScreenOut(screened, comparison.screened_out)) {
      comparison.screened_out.push_back(out);
    }
    for (const ModelAssessment& m : screened) {
      const bool dropped =
          std::any_of(comparison.screened_out.begin(), comparison.screened_out.end(),
                      [&](const ScreenedOut& out) {
                        return out.structure == m.structure && out.deadzone == m.deadzone;
                      });
      if (!dropped) kept.emplace_back(m.structure, m.deadzone);
    }
    candidates = FitCandidates(
        experiments, options, estimation,
        [&](const analysis::ProcessStructure& structure, DeadZoneFit form) {
          return std::find(kept.begin(), kept.end(), std::pair(structure, form)) != kept.end();
        },
        comparison.screened_out);
  } else {
    candidates = FitCandidates(experiments, options, estimation, {}, comparison.screened_out);
  }
  if (candidates.empty()) {
    // Every candidate refused the data: what they refuse is the data's problem (a constant
    // input, a record too short for the deadtime scan), said as the first refusal says it.
    const std::string& reason = comparison.screened_out.front().reason;
    const std::string prefix = kRefusal;
    throw InvalidInput(reason.starts_with(prefix) ? reason.substr(prefix.size()) : reason);
  }
  comparison.models.reserve(candidates.size() + 1);
  // Scores a candidate into comparison.models (or, when its model cannot be simulated,
  // screened_out under auto).
  auto score = [&](ModelAssessment assessment) {
    const ProcessFit& fit = assessment.fit;
    if (!fit.model) {
      // Nothing to score: the assessment says so with its fit's termination.
      assessment.fit_estimation_percent = std::numeric_limits<double>::quiet_NaN();
      comparison.models.push_back(std::move(assessment));
      return;
    }

    std::vector<std::vector<double>> simulated;
    try {
      for (std::size_t e = 0; e < experiments.size(); ++e) {
        simulated.push_back(SimulateFit(fit, e, experiments[e]));
      }
    } catch (const InvalidInput& e) {
      // A model that its own simulation refuses (a pole so slow that its steady state is
      // singular in double precision) is a failed fit of this candidate, not of the others.
      if (!options.screen) throw;
      comparison.screened_out.push_back({CandidateLabel(assessment), assessment.structure,
                                         assessment.deadzone,
                                         fmt::format("its fitted model {} cannot be simulated: {}",
                                                     fit.model->structure().Code(), e.what())});
      return;
    }
    const std::vector<std::size_t> starts(experiments.size(), 0);
    const Pooled head = Pool(simulated, experiments, starts, first);
    assessment.fit_estimation_percent = FitPercent(head.measured, head.model);
    if (held_out) {
      const Pooled tail = Pool(simulated, experiments, first, Sizes(experiments));
      assessment.fit_validation_percent = FitPercent(tail.measured, tail.model);
    } else if (!validation.empty()) {
      std::vector<std::vector<double>> validation_simulated;
      for (const IoData& d : validation) {
        ProcessFit probe = fit;
        probe.experiments.assign(1, FitStart(fit, d));
        validation_simulated.push_back(SimulateFit(probe, 0, d));
      }
      const Pooled all = Pool(validation_simulated, validation,
                              std::vector<std::size_t>(validation.size(), 0), Sizes(validation));
      assessment.fit_validation_percent = FitPercent(all.measured, all.model);
    }
    double ssr = 0.0;
    for (std::size_t k = 0; k < head.measured.size(); ++k) {
      ssr += (head.measured[k] - head.model[k]) * (head.measured[k] - head.model[k]);
    }
    assessment.criteria =
        ComputeInformationCriteria(ssr, head.measured.size(), fit.free_parameters);
    std::vector<double> residual(first[0]);
    for (std::size_t k = 0; k < first[0]; ++k) {
      residual[k] = experiments[0].y()[k] - simulated[0][k];
    }
    const std::span<const double> input(experiments[0].u().data(), first[0]);
    try {
      assessment.residuals = TestResiduals(residual, input, kResidualLags);
    } catch (const InvalidInput&) {
      // A perfect fit has constant residuals: nothing to test, nothing flagged.
    }
    comparison.models.push_back(std::move(assessment));
  };
  for (ModelAssessment& assessment : candidates) score(std::move(assessment));

  // A zero where the data support it (auto): when the candidate the rule chooses is an
  // all-pole linear one whose residuals still follow the input (more than kZeroEvidenceLags
  // of the 51 cross-correlation lags outside the 99 % band: input dynamics its poles do not
  // describe), every all-pole linear candidate of as many poles or fewer is joined by its
  // structure with a zero, fitted from it (a zero can make a lower order right: a third
  // order stands in for a second-order plant with a zero); the rule then decides.
  auto all_pole_linear = [](const ModelAssessment& m) {
    return m.fit.model && !m.structure.zero && !m.structure.integrator &&
           m.deadzone == DeadZoneFit::kNone;
  };
  if (options.screen) {
    std::vector<std::string> first_labels;
    for (const ModelAssessment& m : comparison.models) first_labels.push_back(CandidateLabel(m));
    const Selection first =
        SelectModel(comparison.models, first_labels, comparison.validation_samples);
    const ModelAssessment* chosen = first.index ? &comparison.models[*first.index] : nullptr;
    if (chosen != nullptr && all_pole_linear(*chosen) &&
        chosen->residuals.cross_correlation_lags_outside > kZeroEvidenceLags) {
      std::vector<ProcessFit> seeds;  // copies: comparison.models grows below
      for (const ModelAssessment& m : comparison.models) {
        if (all_pole_linear(m) && m.structure.poles <= chosen->structure.poles) {
          seeds.push_back(m.fit);
        }
      }
      for (const ProcessFit& seed : seeds) {
        ModelAssessment zero;
        zero.structure = {seed.model->structure().poles, true, false};
        ProcessFitOptions zero_options = options.fit;
        zero_options.structure = zero.structure;
        FitRequest request;
        request.estimation_samples = estimation;
        request.seed = &seed;
        try {
          zero.fit = FitProcessModel(experiments, zero_options, request);
          score(std::move(zero));
        } catch (const InvalidInput& e) {
          comparison.screened_out.push_back({CandidateLabel(zero), zero.structure,
                                             DeadZoneFit::kNone,
                                             kRefusal + std::string(e.what())});
        }
      }
    }
  }

  // Recommendation (selection_rule.h).
  const auto& models = comparison.models;
  std::vector<std::string> labels;
  labels.reserve(models.size());
  for (const ModelAssessment& m : models) labels.push_back(CandidateLabel(m));
  Selection selection = SelectModel(models, labels, comparison.validation_samples);
  if (!selection.index) {
    // No candidate met the optimum's tests: the rule among those with a model, said so.
    selection = SelectModel(models, labels, comparison.validation_samples, false);
    if (!selection.index) {
      comparison.selected_index = 0;
      comparison.reason = "no candidate has a model; the first one is shown";
      comparison.warnings.push_back("no fit produced a model: nothing can be recommended");
      return comparison;
    }
    comparison.warnings.push_back(fmt::format(
        "no candidate met the convergence tests; {} is recommended from a fit that stopped "
        "early ({}): it may not be the optimum",
        labels[*selection.index], models[*selection.index].fit.message));
  }
  comparison.selected_index = *selection.index;
  comparison.reason = selection.reason;
  const ModelAssessment& best = models[*selection.index];
  if (best.fit_validation_percent && *best.fit_validation_percent < 70.0) {
    comparison.warnings.push_back(fmt::format(
        "the recommended model explains the validation data poorly ({:.1f} %): the plant may be "
        "non-linear (dead zone, saturation, quantisation) or not of these structures",
        *best.fit_validation_percent));
  }
  // A deadtime at the end of the searched range (within two samples or 2 % of it) is where
  // the scan stopped, not where the data put it: the true one may be longer.
  const double Ts = experiments.front().Ts();
  const double edge = std::max(2.0 * Ts, 0.02 * best.fit.max_delay_s);
  if (best.fit.model && best.fit.model->theta() >= best.fit.max_delay_s - edge) {
    comparison.warnings.push_back(fmt::format(
        "the recommended model's deadtime {:.4g} s lies at the end of the searched range "
        "[0, {:.4g}] s: the true deadtime may be longer; widen the range "
        "(ProcessFitOptions::max_delay_s)",
        best.fit.model->theta(), best.fit.max_delay_s));
  }
  const double nyquist = std::numbers::pi / Ts;
  for (const ModelAssessment& m : models) {
    if (!m.fit.model) continue;
    for (const auto& pole : m.fit.model->ToTransferFunction().Poles()) {
      if (std::abs(pole) > nyquist) {
        comparison.warnings.push_back(
            fmt::format("{} has a pole at {:.3g} rad/s, beyond the Nyquist frequency {:.3g} "
                        "rad/s: the data "
                        "do not support that structure",
                        CandidateLabel(m), std::abs(pole), nyquist));
        break;
      }
    }
  }
  if (best.residuals.autocorrelation_lags_outside > 5) {
    comparison.warnings.push_back(
        fmt::format("the residuals of the recommended model are not white ({} of {} "
                    "autocorrelation lags outside "
                    "the 99 % band): unmodelled dynamics or coloured noise",
                    best.residuals.autocorrelation_lags_outside, kResidualLags));
  }
  return comparison;
}

}  // namespace identune::ident
