// gains.json, written by `identune tune` (and `run`) from the typed tuning result, read
// back by gains_file.h:
//   {"Kp", "Ti", "Td", "b", "N", "N_tuned", "filter_order", "Tf", "Ts", "identune",
//    "objective": {"ise", "horizon_s", "reference", "robust", "name", "value", "values"},
//    "Ms", "ms_limit", "Mt", "Mks", "mt_limit", "mks_limit", "ms_loop", "stable", "ga": {...},
//    "polish", "bounds", "active_bounds", "baselines", "model", "per_model", "warnings",
//    "tradeoff"}
// - N_tuned: whether N was tuned (--N tune), in bounds "N".
// - filter_order 0, 1, 2 and Tf [s] (null for 0): the measurement filter (refined_pid.h).
// - objective: "ise" the set-point ISE of the tuned controller (SetpointIse: the tuning's own
//   value with the default objective, else the models' ISEs combined by the robust rule);
//   "name" the objective (--objective: "setpoint-ise", "load-iae", ...), "value" its value
//   (TuningResult::objective: worst case or mean over the models), "values" every objective
//   on the nominal model {"setpoint_ise", "setpoint_iae", "load_iae", "load_ise", "load_ie"}.
//   ga's "ise" and "history" are the GA's values of that objective.
// - Mt, Mks: the largest over the models (Mks null where the loop has none); mt_limit and
//   mks_limit null when not given. bounds has "Tf": [tf_min, tf_max] when Tf was tuned,
//   "N": [n_min, n_max] when N was.
// - per_model entries and each baseline have "Mt", "Mks" and "values"; a baseline also
//   "objective_value", its value on the tuning's objective.
// - tradeoff (only when swept, TuningSettings::tradeoff): {"limit": "ms" or "mks",
//   "points": [{"limit", "feasible", "objective", "Ms", "Mt", "Mks", "Kp", "Ti", "Td", "b",
//   "N", "filter_order", "Tf"}, ...] (null but limit and feasible for an infeasible point),
//   "chosen": {"limit" (the tuning's own, null for mks without mks_limit), "value" (the
//   tuned controller's Ms or Mks), "objective"}}.
// Absent or non-finite quantities are JSON null.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "identune/workflow/analyze.h"
#include "identune/workflow/export.h"
#include "identune/workflow/fit.h"
#include "identune/workflow/gains_file.h"
#include "identune/workflow/tune.h"

namespace identune::workflow {

/// The object of a feasible tuning (step.result.gains set).
nlohmann::json GainsObject(const TuneStep& step);

/// The gains document `export` reads, made from the tuning in memory rather than from its
/// text: the same doubles (gains.json writes each in round-trip form) and the same checks
/// as ParseGainsDocument; `source` is the file it names (the gains.json beside it).
GainsDocument GainsDocumentOf(const TuneStep& step, std::string_view source);

/// Its text (pretty-printed, ending in a newline).
std::string FormatGainsFile(const TuneStep& step);

}  // namespace identune::workflow
