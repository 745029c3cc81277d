// gains.json, written by `identune tune` (and `run`) from the typed tuning result, read
// back by files/gains_file.h:
//   {"Kp", "Ti", "Td", "b", "N", "Ts", "identune", "objective": {"ise", "horizon_s",
//    "reference", "robust"}, "Ms", "ms_limit", "ms_loop", "stable", "ga": {...}, "polish",
//    "bounds", "active_bounds", "baselines", "model", "per_model", "warnings"}
// Absent or non-finite quantities are JSON null.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "identune/workflow/analyze.h"
#include "identune/workflow/export.h"
#include "identune/workflow/fit.h"
#include "identune/workflow/tune.h"

namespace identune::workflow {

/// The object of a feasible tuning (step.result.gains set).
nlohmann::json GainsObject(const TuneStep& step);

/// Its text (pretty-printed, ending in a newline).
std::string FormatGainsFile(const TuneStep& step);

}  // namespace identune::workflow
