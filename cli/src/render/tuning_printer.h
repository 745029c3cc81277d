// Terminal rendering of a tuning, as `tune` prints it.
#pragma once

#include <string>

#include "commands/steps.h"

namespace identune::cli {

/// The gains, ISE and Ms, the bounds and their warnings, every model of a robust tuning,
/// and the baselines on the nominal model; lines ending in '\n'. `step` is feasible.
std::string FormatTuning(const TuneStep& step);

}  // namespace identune::cli
