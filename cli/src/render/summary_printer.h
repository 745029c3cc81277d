// Terminal rendering of a recording's summary, shared by `data info` and `run`.
#pragma once

#include <string>

#include "identune/ident/data_summary.h"
#include "identune/ident/io_data.h"

namespace identune::cli {

/// Several lines ending in '\n': samples, Ts, duration, a table of the input and output
/// statistics, the time-constant estimate and every warning.
std::string FormatDataSummary(const std::string& source, const ident::IoData& data,
                              const ident::DataSummary& summary);

}  // namespace identune::cli
