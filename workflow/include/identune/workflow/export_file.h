// The export's two forms of one controller: the C99 header (design/firmware_header.h, its
// comment block the provenance lines) and the JSON for run-time loading:
//   {"identune", "type", "prefix", "Ts", "coefficients": {Kp, b, bi, ad, bd, ao, umin, umax},
//    "gains": {Kp, Ti, Td, b, N, Tt, umin, umax}, "provenance": {..., "lines"}}
// Coefficients are the values the firmware's type holds (rounded to float for float);
// infinite limits are null. With a dead-zone compensator the coefficients also hold u0,
// lower, upper, w (design/input_compensator.h; the limits are on the applied u, after it).
// With a measurement filter the coefficients also hold filter_order, f0, f1, f2 and the gains
// filter_order, Tf (refined_pid.h).
#pragma once

#include <string>

#include "identune/workflow/analyze.h"
#include "identune/workflow/export.h"
#include "identune/workflow/fit.h"
#include "identune/workflow/tune.h"

namespace identune::workflow {

std::string FormatExportHeader(const ExportStep& step);
std::string FormatExportJson(const ExportStep& step);

}  // namespace identune::workflow
