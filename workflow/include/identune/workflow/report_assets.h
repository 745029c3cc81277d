// Assets of report.html compiled into the executable.
#pragma once

#include <string_view>

namespace identune::workflow {

/// plotly.min.js (plotly.js-dist-min from the npm registry, MIT licence).
std::string_view PlotlyJs();
/// The report's page and script (cli/report/).
std::string_view ReportHtmlTemplate();
std::string_view ReportJs();

}  // namespace identune::workflow
