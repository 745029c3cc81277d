// Terminal rendering of a tuning, as `tune` prints it.
#pragma once

#include <string>

#include "identune/workflow/analyze.h"
#include "identune/workflow/export.h"
#include "identune/workflow/fit.h"
#include "identune/workflow/tune.h"

namespace identune::cli {

/// The gains, ISE and Ms, the bounds and their warnings, every model of a robust tuning,
/// and the baselines on the nominal model; lines ending in '\n'. `step` is feasible.
std::string FormatTuning(const workflow::TuneStep& step);

/// What filters the derivative: "N 10" ("N 6.3 (tuned)" with `tuned_N`), or with a
/// measurement filter (in whose presence N no longer acts) "filter order 2, Tf 0.004 s".
std::string FilterText(const design::PidGains& gains, bool tuned_N);

}  // namespace identune::cli
