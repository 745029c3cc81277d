// report.html: one self-contained page (Plotly and the data inlined, nothing fetched when
// it opens) that shows a run: the recording, the models and how they compare, the
// frequency responses, the controller and its tuning, robustness and tracking, and the
// run's provenance. The page's script (cli/report/report.js) builds every chart and table
// from the JSON files of the run, embedded verbatim.
//
// Parts of the script that show keys newer files carry (the load response, Mks, the
// objectives table, the trade-off front) sit between "// @if <JSON pointer>" and
// "// @endif" lines, the pointer's first token naming the file ("/gains/tradeoff"). A part
// is on the page where its key is present and not null, and left out otherwise, so that
// older files give the page they gave before the part existed, byte for byte.
#pragma once

#include <string>

namespace identune::workflow {

struct ReportInputs {
  std::string models_json;    ///< models.json (identune fit)
  std::string gains_json;     ///< gains.json (identune tune)
  std::string analysis_json;  ///< analysis.json (identune analyze)
  std::string run_json;       ///< run.json; empty: no provenance section data
};

/// @throws identune::InvalidInput when an input is not a JSON object (naming which).
std::string BuildReport(const ReportInputs& inputs);

}  // namespace identune::workflow
