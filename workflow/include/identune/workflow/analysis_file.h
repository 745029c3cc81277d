// analysis.json, written by `identune analyze` (and `run`) from the typed analysis:
//   {"plant": {"Ku", "Tu_s", "w180_rad_per_s"}, "loop": {stable, encirclements, Ms, Mt,
//    margins, "crossings"}, "sampled_loop": {...} or null, "curves", "sampled_curves",
//    "step": {ise, iae, overshoot, ..., "series", "without_controller"}}
// Absent or non-finite quantities are JSON null; a diverging response is
// {"diverges": true, "ise": null, "iae": null}. The report reads it verbatim.
#pragma once

#include <string>

#include "identune/workflow/analyze.h"
#include "identune/workflow/export.h"
#include "identune/workflow/fit.h"
#include "identune/workflow/tune.h"

namespace identune::workflow {

/// The JSON text (pretty-printed, ending in a newline); never contains NaN or Inf.
std::string FormatAnalysisFile(const AnalyzeStep& step);

}  // namespace identune::workflow
