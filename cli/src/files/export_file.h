// The export's two forms of one controller: the C99 header (design/firmware_header.h, its
// comment block the provenance lines) and the JSON for run-time loading:
//   {"identune", "type", "prefix", "Ts", "coefficients": {Kp, b, bi, ad, bd, ao, umin, umax},
//    "gains": {Kp, Ti, Td, b, N, Tt, umin, umax}, "provenance": {..., "lines"}}
// Coefficients are the values the firmware's type holds (rounded to float for float);
// infinite limits are null.
#pragma once

#include <string>

#include "commands/steps.h"

namespace identune::cli {

std::string FormatExportHeader(const ExportStep& step);
std::string FormatExportJson(const ExportStep& step);

}  // namespace identune::cli
