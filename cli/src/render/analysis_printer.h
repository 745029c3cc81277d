// Terminal rendering of a loop analysis, as `analyze` prints it.
#pragma once

#include <string>

#include "identune/workflow/analyze.h"
#include "identune/workflow/export.h"
#include "identune/workflow/fit.h"
#include "identune/workflow/tune.h"

namespace identune::cli {

/// The plant and its ultimate gain, the controller, the Nyquist verdict, Ms/Mt and the
/// margins (continuous, and sampled when analysed), and the simulated response with and
/// without the controller, named by its reference (unit step or profile) and its length.
std::string FormatAnalysis(const workflow::AnalyzeStep& step);

}  // namespace identune::cli
