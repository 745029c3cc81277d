// Terminal rendering of a loop analysis, as `analyze` prints it.
#pragma once

#include <string>

#include "commands/steps.h"

namespace identune::cli {

/// The plant and its ultimate gain, the controller, the Nyquist verdict, Ms/Mt and the
/// margins (continuous, and sampled when analysed), and the simulated response with and
/// without the controller, named by its reference (unit step or profile) and its length.
std::string FormatAnalysis(const AnalyzeStep& step);

}  // namespace identune::cli
