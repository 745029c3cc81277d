// The tuning step of the workflow (`identune tune`, `run`, `batch` and identune.tune): the
// settings, the plant set a tuning starts from (a fit in memory or a models file), the
// GA's result with the baselines and warnings, and with a trade-off setting the front of
// the best objective against the Ms or Mks limit (design/tradeoff.h). Progress is reported
// through callbacks; gains_json.h turns a TuneStep into gains.json.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "identune/analysis/input_map.h"
#include "identune/analysis/transfer_function.h"
#include "identune/design/pid_tuner.h"
#include "identune/design/tradeoff.h"
#include "identune/ident/model_comparison.h"
#include "identune/workflow/choices.h"
#include "identune/workflow/model_file.h"

namespace identune::workflow {

/// The tuning settings that `tune` and `run` share (one declaration: AddTuningOptions in
/// commands.h). `tuning` holds the library's options as parsed; Ts and the reference are
/// resolved by ResolveTuning.
struct TuningSettings {
  design::TuningOptions tuning;
  std::string reference = "step";  ///< "step" or a CSV (time,r) at Ts
  bool robust = false;
  int robust_samples = 0;
  bool no_polish = false;
  bool compare_paper = false;
  bool Ts_given = false;  ///< --Ts on the command line (else the recording's)
  /// After a feasible tuning, the front of the best objective against this limit (none: no
  /// sweep): `tradeoff_points` tunings with the limit spaced a factor 4 below and above the
  /// tuning's own (design::TradeoffLimits; for mks without mks_limit, the tuned Mks).
  TradeoffChoice tradeoff = TradeoffChoice::kNone;
  int tradeoff_points = 10;  ///< >= 2
};

/// Checks settings set field by field (Python; the CLI checks each flag by the same rules
/// as it parses): every number by its rule (setting_rules.h), named as Python's keywords
/// name them (ms_limit, population, kp_max, ...). @throws SettingError naming the field.
/// Also the settings that act only together (CheckTuningCombination).
void CheckTuningSettings(const TuningSettings& settings);

/// The settings that act only together: Tf and tf_max need a measurement filter
/// (filter_order 1 or 2), a tuned N (N "tune") none, and tf_max bounds a tuned Tf, not a
/// fixed one. The CLI checks it
/// after parsing, Python in CheckTuningSettings. @throws SettingError naming the field, its
/// rule naming the other one as TuningOptions::filter_order or ::Tf (InSettingTerms and
/// InFlagTerms put them in the keyword's or the flag's terms).
void CheckTuningCombination(const TuningSettings& settings);

/// The library's options for this tuning: Ts from the command line, else the recording's
/// (`recorded_Ts`, from a models.json), else the default; the reference profile read at
/// that Ts (it sets the horizon); the polish. @throws InvalidInput for invalid settings.
design::TuningOptions ResolveTuning(const TuningSettings& settings,
                                    std::optional<double> recorded_Ts);

/// The plant models a tuning starts from: as a models.json (or a model file) holds them, or
/// as the fit has just produced them (`identune run`).
struct PlantSet {
  std::vector<ModelEntry> entries;     ///< every model, in file order
  analysis::TransferFunction nominal;  ///< the requested order, else the selected one
  std::optional<int> order;            ///< the order asked for (names the nominal model)
  std::optional<double> nominal_fit_percent;
  std::string name;  ///< how gains.json names the model file
  /// The nominal model's input characteristic (dead zone, offset); identity: linear. The
  /// tuning simulates it with its compensator for every model.
  analysis::InputMap input{};
};
/// The models of `comparison` as a models.json written from it holds them (the same
/// doubles: every number is written in round-trip form), comparison.models[index] the
/// nominal one, as `tune --model models.json` reads them: no order asked for (gains.json
/// calls the nominal model "nominal"; set `order` for `tune --order K`'s names).
PlantSet PlantsOf(const ident::Comparison& comparison, std::size_t index, std::string name);

struct BaselineRow {
  std::string key, label;
  std::optional<design::PidGains> gains;  ///< absent: the rule does not apply (note says why)
  std::string note;
  design::LoopPerformance performance;
};

struct TuneStep {
  design::TuningResult result;   ///< feasible or not, and why
  design::TuningOptions tuning;  ///< as resolved (Ts, horizon, reference, polish)
  TuningSettings settings;
  std::vector<analysis::TransferFunction> models;  ///< nominal first
  std::vector<std::string> names;                  ///< of `models`, e.g. "order 2 draw 1"
  std::vector<BaselineRow> baselines;              ///< on the nominal model
  std::vector<std::string> warnings;               ///< the active bounds, what to widen
  std::optional<double> nominal_fit_percent;
  std::string model_name;  ///< gains.json's "model": "file"
  double seconds = 0.0;    ///< the GA's wall-clock time (printed, never written)
  /// With settings.tradeoff and a feasible tuning: the front, every point kept (an
  /// infeasible one has feasible false); `tradeoff_center` its centre, the tuning's own
  /// limit (ms_limit, mks_limit) or, for mks without one, the tuned Mks.
  std::optional<design::TradeoffFront> tradeoff;
  double tradeoff_center = 0.0;
};

/// The set-point ISE of the tuned controller (gains.json's "objective": {"ise"}): the
/// tuning's objective itself when that is the set-point ISE, else the models' set-point
/// ISEs combined as the objective is (worst case or mean). `step` is feasible.
double SetpointIse(const TuneStep& step);

/// The trade-off sweep's progress: `done` of `total` points tuned.
using TradeoffProgress = std::function<void(int done, int total)>;

/// @throws InvalidInput for a plant set the options cannot use (e.g. draws without
/// standard deviations).
TuneStep Tune(const PlantSet& plants, const design::TuningOptions& tuning,
              const TuningSettings& settings, const design::TuningProgress& progress = {},
              const TradeoffProgress& tradeoff_progress = {});
/// What `identune tune --model MODEL [--order K]` tunes: the plant set read from the model
/// file or models.json, the tuning resolved on its recorded Ts. The caller checks
/// result.IsSolutionUsable() and writes FormatGainsFile(step) (gains_json.h).
/// @throws InvalidInput, FileError.
TuneStep TuneModelFile(const std::string& model, std::optional<int> order,
                       const TuningSettings& settings, const design::TuningProgress& progress = {},
                       const TradeoffProgress& tradeoff_progress = {});

}  // namespace identune::workflow
