// Terminal rendering of a recording's summary, shared by `data info` and `run`.
#pragma once

#include <string>
#include <vector>

#include "identune/ident/data_summary.h"
#include "identune/ident/io_data.h"
#include "identune/ident/mat_reader.h"

namespace identune::cli {

/// Several lines ending in '\n': samples, Ts, duration, a table of the input and output
/// statistics, the time-constant estimate and every warning.
std::string FormatDataSummary(const std::string& source, const ident::IoData& data,
                              const ident::DataSummary& summary);

/// The variables of a .mat file for `data info`, one per line: name, size, class and how
/// it can be read ("yes", "log:1 .. log:3" for a matrix's columns, or "no: why").
std::string FormatMatVariables(const std::string& source,
                               const std::vector<ident::MatVariable>& variables);

}  // namespace identune::cli
