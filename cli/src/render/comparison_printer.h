// Terminal rendering of a model comparison, as `fit` prints it.
#pragma once

#include <string>
#include <vector>

#include "identune/ident/io_data.h"
#include "identune/ident/model_comparison.h"
#include "identune/ident/spectral_analysis.h"

namespace identune::cli {

/// Every order with its parameters (value ± 1 sd), offsets, fit %, criteria, residual
/// tests and solver outcome, then the recommendation and the warnings.
std::string FormatComparison(const ident::Comparison& c, const std::vector<ident::IoData>& data);

/// One line: how many of the estimate's reliable bins each model's band test passes
/// (`agreement`: per model of `c`, as FitStep holds it).
std::string FormatAgreement(const ident::Comparison& c,
                            const ident::EmpiricalFrequencyResponse& estimate,
                            const std::vector<ident::EstimateAgreement>& agreement);

}  // namespace identune::cli
