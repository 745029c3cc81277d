#include "identune/workflow/report.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <string_view>

#include "identune/analysis/error.h"
#include "identune/workflow/json_util.h"
#include "identune/workflow/report_assets.h"

namespace identune::workflow {
namespace {

// JSON placed inside <script type="application/json">: "</" would end the element early.
std::string ScriptSafe(const nlohmann::json& value) {
  std::string text = FormatJson(value);
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '<' && i + 1 < text.size() && text[i + 1] == '/') {
      out += "<\\/";
      ++i;
    } else {
      out += text[i];
    }
  }
  return out;
}

void Replace(std::string& text, std::string_view marker, std::string_view value) {
  const std::size_t at = text.find(marker);
  if (at == std::string::npos) throw std::logic_error("report template lacks a marker");
  text.replace(at, marker.size(), value);
}

}  // namespace

std::string BuildReport(const ReportInputs& in) {
  const nlohmann::json models = ParseJsonObject(in.models_json, "models.json");
  const nlohmann::json gains = ParseJsonObject(in.gains_json, "gains.json");
  const nlohmann::json analysis = ParseJsonObject(in.analysis_json, "analysis.json");
  const nlohmann::json run =
      in.run_json.empty() ? nlohmann::json::object() : ParseJsonObject(in.run_json, "run.json");
  std::string page(ReportHtmlTemplate());
  // Markers are replaced from the last in the page to the first, so that no inserted text
  // (a file name, the library) is ever searched for a marker.
  Replace(page, "@REPORT_JS@", ReportJs());
  const std::string_view plotly = PlotlyJs();
  // Inside <script>, "</script" would end the element; the minified library has none, and
  // the check keeps a future version from breaking the page silently.
  if (plotly.find("</script") != std::string_view::npos) {
    throw std::logic_error("plotly.min.js contains </script");
  }
  Replace(page, "@PLOTLY_JS@", plotly);
  Replace(page, "@RUN@", ScriptSafe(run));
  Replace(page, "@ANALYSIS@", ScriptSafe(analysis));
  Replace(page, "@GAINS@", ScriptSafe(gains));
  Replace(page, "@MODELS@", ScriptSafe(models));
  return page;
}

}  // namespace identune::workflow
