// analysis.json, written by `identune analyze` (and `run`) from the typed analysis:
//   {"plant": {"Ku", "Tu_s", "w180_rad_per_s"}, "loop": {stable, encirclements, Ms, Mt, Mks,
//    margins, "crossings"}, "sampled_loop": {...} or null, "curves", "sampled_curves",
//    "step": {ise, iae, overshoot, ..., "series", "without_controller"},
//    "load_response": {"load": 1, ise, iae, ie, peak_abs_y, peak_time_s,
//                      "series": {"time_s", "y", "u"}}}
// Mks is null without a controller; "load_response" (LoadResponse of analyze.h: reference 0,
// a unit step load at the plant input from t = 0) is written with a controller only.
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
