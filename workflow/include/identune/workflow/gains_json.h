// gains.json, written by `identune tune` (and `run`) from the typed tuning result, read
// back by gains_file.h:
//   {"Kp", "Ti", "Td", "b", "N", "Ts", "identune", "objective": {"ise", "horizon_s",
//    "reference", "robust"}, "Ms", "ms_limit", "ms_loop", "stable", "ga": {...}, "polish",
//    "bounds", "active_bounds", "baselines", "model", "per_model", "warnings"}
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
