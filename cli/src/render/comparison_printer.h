// Terminal rendering of a model comparison, shared by `fit` and `run`.
#pragma once

#include <string>
#include <vector>

#include "identune/ident/io_data.h"
#include "identune/ident/model_comparison.h"

namespace identune::cli {

/// Every order with its parameters (value ± 1 sd), offsets, fit %, criteria, residual
/// tests and solver outcome, then the recommendation and the warnings.
std::string FormatComparison(const ident::Comparison& c, const std::vector<ident::IoData>& data);

}  // namespace identune::cli
