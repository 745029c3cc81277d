// identune tune: the paper's GA for the refined PID under an Ms limit (design/pid_tuner.h),
// with the classical rules as baselines and, with --robust, one controller for several
// models. Writes gains.json (the file `analyze --pid` and `export` read).
#include "identune/workflow/tune.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "identune/analysis/error.h"
#include "identune/analysis/process_model.h"
#include "identune/analysis/random.h"
#include "identune/design/input_compensator.h"
#include "identune/design/pid_tuner.h"
#include "identune/design/tradeoff.h"
#include "identune/design/tuning_rules.h"
#include "identune/ident/model_draws.h"
#include "identune/workflow/analyze.h"
#include "identune/workflow/export.h"
#include "identune/workflow/fit.h"
#include "identune/workflow/gains_json.h"
#include "identune/workflow/model_file.h"
#include "identune/workflow/models_file.h"
#include "identune/workflow/read_file.h"
#include "identune/workflow/reference_profile.h"
#include "identune/workflow/setting_error.h"
#include "identune/workflow/setting_rules.h"
#include "identune/workflow/text_format.h"

namespace identune::workflow {
namespace {

// "P1DI", or "order 2" for an entry without a recorded structure.
std::string EntryName(const ModelEntry& e) {
  return e.structure ? e.structure->Code() : fmt::format("order {}", e.order);
}

// The fitted parameters of a models.json entry as ident draws them: with the file's
// covariance when it has one, else each parameter independently from its stddev.
ident::FittedParameters Fitted(const ModelEntry& e, const std::string& file,
                               std::vector<std::string>* warnings) {
  ident::FittedParameters fitted;
  fitted.structure = e.structure.value_or(analysis::ProcessStructure{e.order, false, false});
  if (e.covariance.empty()) {
    warnings->push_back(fmt::format(
        "{}: order {} has no covariance (a models.json from an older identune, or a fit whose "
        "covariance could not be computed): its draws take each parameter independently from "
        "its standard deviation",
        file, e.order));
    for (const auto& [name, value] : e.parameters) {
      const auto s = e.stddev.find(name);
      fitted.parameters.push_back(
          {name, value, s == e.stddev.end() ? std::nullopt : std::optional<double>(s->second)});
    }
    return fitted;
  }
  for (const std::string& name : e.covariance_names) {
    const auto p = e.parameters.find(name);
    if (p == e.parameters.end()) {
      throw InvalidInput(fmt::format("{}: order {}: the covariance names {}, which has no value",
                                     file, e.order, name));
    }
    fitted.parameters.push_back({name, p->second, std::nullopt});
  }
  fitted.covariance = e.covariance;
  return fitted;
}

// The models tuned for, nominal first, and their names.
void Models(const PlantSet& plants, const TuningSettings& s, std::uint64_t seed,
            std::vector<analysis::TransferFunction>* models, std::vector<std::string>* names,
            std::vector<std::string>* warnings) {
  if (!s.robust) {
    names->push_back(plants.order ? fmt::format("order {}", *plants.order) : "nominal");
    models->push_back(plants.nominal);
    return;
  }
  // The nominal model first: the requested or selected order sets the bounds. Only models
  // of the nominal's kind take part (integrating or not, and the same input map, whose
  // compensator is the controller's): a self-regulating and an integrating fit of one
  // recording describe different plants, not one plant's uncertainty.
  const auto integrating = [](const analysis::TransferFunction& g) {
    return g.den().back() == 0.0;
  };
  std::vector<ModelEntry> entries;
  for (const ModelEntry& e : plants.entries) {
    if (integrating(e.model) == integrating(plants.nominal) &&
        e.input.offset == plants.input.offset &&
        e.input.deadzone.has_value() == plants.input.deadzone.has_value()) {
      entries.push_back(e);
    }
  }
  std::stable_partition(entries.begin(), entries.end(), [&](const ModelEntry& e) {
    return e.model.den() == plants.nominal.den() && e.model.num() == plants.nominal.num();
  });
  for (const ModelEntry& e : entries) {
    models->push_back(e.model);
    names->push_back(EntryName(e));
  }
  analysis::Random random(seed);
  for (const ModelEntry& e : entries) {
    if (s.robust_samples > 0 && e.parameters.empty()) {
      throw InvalidInput(fmt::format(
          "{}: --robust-samples needs fitted parameters with standard deviations (a models.json "
          "from identune fit)",
          plants.name));
    }
    if (s.robust_samples == 0) continue;
    ident::ModelDraws draws;
    try {
      draws = ident::DrawModels(Fitted(e, plants.name, warnings), s.robust_samples, random);
    } catch (const InvalidInput& error) {
      throw InvalidInput(fmt::format("{}: order {}: {}", plants.name, e.order, error.what()));
    }
    for (std::size_t k = 0; k < draws.models.size(); ++k) {
      models->push_back(draws.models[k].ToTransferFunction());
      names->push_back(fmt::format("{} draw {}", EntryName(e), k + 1));
    }
  }
}

// The fit % that the model set records for the nominal model, if any.
std::optional<double> NominalFit(const std::vector<ModelEntry>& entries,
                                 const analysis::TransferFunction& g) {
  for (const ModelEntry& e : entries) {
    if (e.order == g.order() && e.model.den() == g.den() && e.model.num() == g.num()) {
      return e.fit_percent;
    }
  }
  return std::nullopt;
}

std::vector<BaselineRow> Baselines(const analysis::TransferFunction& plant,
                                   const design::TuningResult& r,
                                   const design::TuningOptions& tuning, bool compare_paper) {
  const double N = tuning.N;
  std::vector<BaselineRow> rows;
  rows.push_back({"ziegler_nichols", "Ziegler-Nichols", std::nullopt, "", {}});
  const design::RuleResult zn = design::ZieglerNichols(r.bounds.Ku, r.bounds.Tu_s, N);
  rows.back().gains = zn.gains;
  rows.back().note = zn.note;
  try {
    const design::Fopdt f = design::ApproximateFopdt(plant);
    for (const auto& [key, label, rule] : {std::tuple{"amigo", "AMIGO", design::Amigo(f, N)},
                                           std::tuple{"simc", "SIMC (PI)", design::Simc(f, N)}}) {
      rows.push_back({key, label, rule.gains, rule.note, {}});
    }
  } catch (const InvalidInput& e) {
    rows.push_back({"amigo", "AMIGO", std::nullopt, e.what(), {}});
    rows.push_back({"simc", "SIMC (PI)", std::nullopt, e.what(), {}});
  }
  if (compare_paper) {
    rows.push_back({"paper_table3",
                    "paper Table 3",
                    design::PidGains(1.5396, 0.5203, 0.01808, 1.6685, N),
                    "Hsieh & Chang (2014), Table 3",
                    {}});
  }
  for (BaselineRow& row : rows) {
    if (row.gains) row.performance = design::EvaluateController(plant, *row.gains, tuning);
  }
  return rows;
}

std::vector<std::string> BoundWarnings(const design::TuningResult& r) {
  std::vector<std::string> warnings;
  for (const auto& a : r.active_bounds) {
    // The bound's field: the files name it as a setting (kp_max), the CLI as its flag
    // (--kp-max): InSettingTerms, InFlagTerms.
    const std::string option = a.parameter == "Kp"   ? "TuningOptions::kp_max"
                               : a.parameter == "Ti" ? "TuningOptions::ti_max"
                               : a.parameter == "Td" ? "TuningOptions::td_max"
                               : a.parameter == "Tf" ? "TuningOptions::tf_max"
                                                     : "TuningOptions::b_max";
    // (Every lower bound is 0 but the tuned Tf's, Ts, and N's.) A tuned N's range is fixed
    // (design::kTunedNMax): on its top, the noise limit is what would set it.
    if (a.parameter == "N") {
      warnings.push_back(
          a.upper ? fmt::format("N sits on the top {} of its tuned range: the fastest derivative "
                                "filter wins where nothing limits the noise reaching the control "
                                "(set TuningOptions::mks_limit)",
                                FormatNumber(a.bound))
                  : fmt::format("N sits on its lower bound {}", FormatNumber(a.bound)));
      continue;
    }
    warnings.push_back(
        a.upper ? fmt::format("{} sits on its upper bound {}: the optimum may lie beyond it "
                              "(widen {})",
                              a.parameter, FormatNumber(a.bound), option)
                : fmt::format("{} sits on its lower bound {}", a.parameter, FormatNumber(a.bound)));
  }
  return warnings;
}

// The front of the tuning's best objective against its Ms or Mks limit, around the tuning's
// own limit (or, for Mks without one, below the tuned Mks); nullopt with a warning where
// there is no Mks to centre it on or no room above Mks's floor.
std::optional<design::TradeoffFront> SweepFront(TuneStep& step, const TradeoffProgress& progress) {
  const design::TuningResult& r = step.result;
  const TuningSettings& s = step.settings;
  const bool ms = s.tradeoff == TradeoffChoice::kMs;
  const std::optional<double> center = ms ? std::optional(step.tuning.ms_limit)
                                          : (step.tuning.mks_limit ? step.tuning.mks_limit : r.Mks);
  if (!center) {
    step.warnings.push_back(
        "no trade-off front: the tuned loop has no Mks to centre it on; give "
        "TuningOptions::mks_limit");
    return std::nullopt;
  }
  step.tradeoff_center = *center;
  const design::TradeoffLimit limit = ms ? design::TradeoffLimit::kMs : design::TradeoffLimit::kMks;
  std::vector<double> limits;
  if (ms) {
    limits = design::TradeoffLimits(limit, *center, s.tradeoff_points);
  } else {
    // Mks >= 1/|G(0)| for every controller with integral action: the front starts just
    // above that floor (a limit below it is infeasible by construction). Around a given
    // limit: a factor 4 below (not under the floor) and above it. Without one, the tuned
    // Mks is where the limit stops binding: the front runs from a sixteenth of it (or the
    // floor) up to it.
    const double floor = 1.05 * design::MksFloor(step.models);
    const bool given = step.tuning.mks_limit.has_value();
    const double hi = given ? 4.0 * *center : *center;
    const double lo = std::max(given ? *center / 4.0 : *center / 16.0, floor);
    if (!(lo < hi)) {
      step.warnings.push_back(fmt::format(
          "no trade-off front: Mks {} is already at its floor 1/|G(0)| = {} (every controller "
          "with integral action has Mks >= 1/|G(0)|)",
          FormatNumber(*center), FormatNumber(floor / 1.05)));
      return std::nullopt;
    }
    limits = design::GeometricLimits(lo, hi, s.tradeoff_points);
  }
  return design::SweepTradeoff(step.models, step.tuning, limit, limits, progress);
}

}  // namespace

double SetpointIse(const TuneStep& step) {
  const design::TuningResult& r = step.result;
  if (step.tuning.objective == design::TuningObjective::kSetpointIse) return r.objective;
  double worst = 0.0, sum = 0.0;
  for (const design::LoopPerformance& p : r.per_model) {
    worst = std::max(worst, p.ise);
    sum += p.ise;
  }
  return step.tuning.robust_objective == design::RobustObjective::kWorstCase
             ? worst
             : sum / static_cast<double>(r.per_model.size());
}

void CheckTuningCombination(const TuningSettings& s) {
  const design::TuningOptions& t = s.tuning;
  if (t.tune_N && t.filter_order != 0) {
    throw SettingError("N",
                       "is tuned only without a measurement filter "
                       "(TuningOptions::filter_order): with one N does not act");
  }
  if (t.Tf && t.filter_order == 0) {
    throw SettingError("Tf", "needs a measurement filter (TuningOptions::filter_order 1 or 2)");
  }
  if (t.tf_max && t.filter_order == 0) {
    throw SettingError("tf_max", "needs a measurement filter (TuningOptions::filter_order 1 or 2)");
  }
  if (t.tf_max && t.Tf) {
    throw SettingError("tf_max", "bounds a tuned Tf, not a fixed one (TuningOptions::Tf)");
  }
}

void CheckTuningSettings(const TuningSettings& s) {
  const design::TuningOptions& t = s.tuning;
  Require("ms_limit", t.ms_limit);
  Require("population", t.ga.population);
  Require("generations", t.ga.generations);
  Require("crossover", t.ga.crossover);
  Require("mutation", t.ga.mutation);
  Require("selective_pressure", t.ga.selective_pressure);
  Require("Ts", t.closed_loop.Ts);
  Require("horizon_s", t.closed_loop.horizon_s);
  Require("N", t.N);
  Require("b_max", t.b_max);
  Require("kp_max", t.kp_max);
  Require("ti_max", t.ti_max);
  Require("td_max", t.td_max);
  Require("robust_samples", s.robust_samples);
  Require("threads", t.ga.threads);
  Require("mt_limit", t.mt_limit);
  Require("mks_limit", t.mks_limit);
  Require("filter_order", t.filter_order);
  Require("Tf", t.Tf);
  Require("tf_max", t.tf_max);
  Require("tradeoff_points", s.tradeoff_points);
  CheckTuningCombination(s);
}

design::TuningOptions ResolveTuning(const TuningSettings& s, std::optional<double> recorded_Ts) {
  design::TuningOptions t = s.tuning;
  t.polish = !s.no_polish;
  // A controller runs at the rate the plant was recorded at, unless told otherwise.
  if (!s.Ts_given && recorded_Ts) t.closed_loop.Ts = *recorded_Ts;
  if (s.reference != "step") {
    t.closed_loop.reference = ReadReferenceProfile(s.reference, t.closed_loop.Ts);
    t.closed_loop.horizon_s =
        static_cast<double>(t.closed_loop.reference.size()) * t.closed_loop.Ts;
  }
  ThrowIfInvalid(t);
  return t;
}

PlantSet PlantsOf(const ident::Comparison& comparison, std::size_t index, std::string name) {
  std::vector<ModelEntry> entries;
  std::optional<std::size_t> at;
  for (std::size_t i = 0; i < comparison.models.size(); ++i) {
    const ident::ModelAssessment& m = comparison.models[i];
    if (!m.fit.model) continue;  // a failed fit is not in the file either
    if (i == index) at = entries.size();
    entries.push_back(EntryOf(m));
  }
  if (!at) {
    throw InvalidInput(fmt::format("{}: the recommended {} has no model", name,
                                   comparison.models.at(index).structure.Code()));
  }
  const auto nominal = entries.begin() + static_cast<std::ptrdiff_t>(*at);
  const analysis::TransferFunction g = nominal->model;
  const analysis::InputMap input = nominal->input;
  const std::optional<double> fit = NominalFit(entries, g);
  return PlantSet{std::move(entries), g, std::nullopt, fit, std::move(name), input};
}

TuneStep Tune(const PlantSet& plants, const design::TuningOptions& options,
              const TuningSettings& settings, const design::TuningProgress& progress,
              const TradeoffProgress& tradeoff_progress) {
  // A plant with a dead zone or offset: the loop the objective simulates runs through it,
  // with its compensator (which gains.json then records for the export).
  design::TuningOptions tuning = options;
  if (!plants.input.IsIdentity()) {
    tuning.closed_loop.plant_input = plants.input;
    tuning.closed_loop.compensator = design::CompensatorFor(plants.input);
  }
  TuneStep step{{},          tuning, settings,     {}, {}, {}, {}, plants.nominal_fit_percent,
                plants.name, 0.0,    std::nullopt, 0.0};
  Models(plants, settings, tuning.ga.seed, &step.models, &step.names, &step.warnings);
  const auto start = std::chrono::steady_clock::now();
  step.result = design::TunePid(step.models, tuning, progress);
  step.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!step.result.IsSolutionUsable()) return step;
  step.baselines = Baselines(step.models.front(), step.result, tuning, settings.compare_paper);
  for (std::string& w : BoundWarnings(step.result)) step.warnings.push_back(std::move(w));
  if (settings.tradeoff != TradeoffChoice::kNone) {
    step.tradeoff = SweepFront(step, tradeoff_progress);
  }
  return step;
}

namespace {

// The plant set of a model file or models.json; with --robust the whole set is checked
// before the nominal model, without it after.
PlantSet ReadPlants(const ModelDocument& document, std::optional<int> order, bool robust) {
  if (robust) {
    std::vector<ModelEntry> entries = ModelSetOf(document);
    Plant nominal = PlantOf(document, order);
    const std::optional<double> fit = NominalFit(entries, nominal.model);
    return PlantSet{std::move(entries), std::move(nominal.model), order, fit, document.source,
                    nominal.input};
  }
  Plant nominal = PlantOf(document, order);
  std::vector<ModelEntry> entries = ModelSetOf(document);
  const std::optional<double> fit = NominalFit(entries, nominal.model);
  return PlantSet{std::move(entries), std::move(nominal.model), order, fit, document.source,
                  nominal.input};
}

}  // namespace

TuneStep TuneModelFile(const std::string& model, std::optional<int> order,
                       const TuningSettings& settings, const design::TuningProgress& progress,
                       const TradeoffProgress& tradeoff_progress) {
  // The file is read and parsed once; the recording's Ts is looked up first (when needed),
  // the models after the reference profile, the order in which the checks have always run.
  std::optional<ModelDocument> document;
  std::optional<double> recorded;
  if (!settings.Ts_given) {
    document = ParseModelDocument(ReadFile(model), model);
    recorded = RecordedSampleTime(*document);
  }
  const design::TuningOptions tuning = ResolveTuning(settings, recorded);
  if (!document) document = ParseModelDocument(ReadFile(model), model);
  return Tune(ReadPlants(*document, order, settings.robust), tuning, settings, progress,
              tradeoff_progress);
}

}  // namespace identune::workflow
