#include "identune/workflow/report.h"

#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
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

// The file a part's condition names: "/gains/tradeoff" is gains.json's "tradeoff".
struct Files {
  const nlohmann::json &models, &gains, &analysis, &run;
  bool Has(std::string_view pointer) const {
    const std::size_t slash = pointer.find('/', 1);
    if (!pointer.starts_with('/') || slash == std::string_view::npos) {
      throw std::logic_error("report.js: a part's condition is not /file/key");
    }
    const std::string_view file = pointer.substr(1, slash - 1);
    const nlohmann::json* root = file == "models"     ? &models
                                 : file == "gains"    ? &gains
                                 : file == "analysis" ? &analysis
                                 : file == "run"      ? &run
                                                      : nullptr;
    if (root == nullptr) throw std::logic_error("report.js: a part's condition names no file");
    const nlohmann::json::json_pointer key{std::string(pointer.substr(slash))};
    return root->contains(key) && !root->at(key).is_null();
  }
};

// report.js with its optional parts chosen: the lines from "// @if <pointer>" to
// "// @endif" (each directive alone on its line) stay, less the two directives, where the
// JSON pointer names a value other than null in one of the files, and go otherwise. So
// files without the keys a part shows get the page they got before the part existed, byte
// for byte.
std::string ChooseParts(std::string_view script, const Files& files) {
  constexpr std::string_view kIf = "// @if ", kEnd = "// @endif";
  std::string out;
  out.reserve(script.size());
  bool inside = false, keep = true;
  while (!script.empty()) {
    const std::size_t end = script.find('\n');
    const std::string_view line =
        script.substr(0, end == std::string_view::npos ? script.size() : end + 1);
    script.remove_prefix(line.size());
    const std::size_t indent = std::min(line.find_first_not_of(' '), line.size());
    std::string_view text = line.substr(indent);
    if (text.ends_with('\n')) text.remove_suffix(1);
    if (text.starts_with(kIf)) {
      if (inside) throw std::logic_error("report.js: nested // @if");
      inside = true;
      keep = files.Has(text.substr(kIf.size()));
    } else if (text == kEnd) {
      if (!inside) throw std::logic_error("report.js: // @endif without // @if");
      inside = false;
      keep = true;
    } else if (keep) {
      out += line;
    }
  }
  if (inside) throw std::logic_error("report.js: // @if without // @endif");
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
  Replace(page, "@REPORT_JS@", ChooseParts(ReportJs(), {models, gains, analysis, run}));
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
