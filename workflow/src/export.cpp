// identune export: tuned gains become what the firmware runs, a C99 header
// (design/firmware_header.h) or the same coefficients as JSON, with where the numbers came
// from: model, tuning settings, the loop's exact-deadtime analysis, Ts and the gains.
#include "identune/workflow/export.h"

#include <fmt/format.h>

#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "identune/analysis/error.h"
#include "identune/analysis/loop_analysis.h"
#include "identune/design/firmware_header.h"
#include "identune/design/input_compensator.h"
#include "identune/workflow/analyze.h"
#include "identune/workflow/export_file.h"
#include "identune/workflow/fit.h"
#include "identune/workflow/gains_file.h"
#include "identune/workflow/json_util.h"
#include "identune/workflow/model_file.h"
#include "identune/workflow/read_file.h"
#include "identune/workflow/setting_rules.h"
#include "identune/workflow/text_format.h"
#include "identune/workflow/tune.h"

namespace identune::workflow {
namespace {

using nlohmann::json;

// A provenance value as the gains file holds it: a number as FormatNumber writes it, other
// JSON as its text, "?" when absent (provenance is informative: an odd value is shown as
// it is, never an error).
std::string Or(const json& object, const char* key) {
  if (!object.is_object() || !object.contains(key) || object[key].is_null()) return "?";
  const json& v = object[key];
  return v.is_number() ? FormatNumber(v.get<double>()) : v.dump();
}

// A string member, or `fallback` when absent or not a string.
std::string Text(const json& object, const char* key, const char* fallback) {
  if (object.is_object() && object.contains(key) && object[key].is_string()) {
    return object[key].get<std::string>();
  }
  return fallback;
}

// The objective's provenance line: the paper's ISE as it has always read, another objective
// by its name and value beside the set-point ISE.
std::string ObjectiveLine(const json& objective) {
  const std::string name = Text(objective, "name", "setpoint-ise");
  const std::string reference = Text(objective, "reference", "step");
  if (name == "setpoint-ise") {
    return fmt::format("objective: ISE {} over {} s ({})", Or(objective, "ise"),
                       Or(objective, "horizon_s"), reference);
  }
  return fmt::format(
      "objective: {} {} over {} s ({}; set-point ISE {})", name, Or(objective, "value"),
      Or(objective, "horizon_s"),
      name.rfind("load", 0) == 0 ? std::string("unit load step at the plant input") : reference,
      Or(objective, "ise"));
}

// The provenance lines of the header comment, and the same as JSON, into `step`.
void Describe(const json& file, const std::optional<analysis::TransferFunction>& model,
              const std::optional<analysis::LoopAnalysis>& analysed, ExportStep& step) {
  const design::PidGains& g = step.gains;
  std::vector<std::string>& lines = step.provenance_lines;
  json& object = step.provenance;
  lines.push_back(
      fmt::format("exported by identune {}; gains {}", IDENTUNE_VERSION,
                  file.contains("identune") && file["identune"].is_string()
                      ? fmt::format("tuned by identune {}", file["identune"].get<std::string>())
                      : std::string("hand-written")));
  object["identune"] = IDENTUNE_VERSION;
  if (model) {
    const json& m = file["model"];
    const std::string fit = m.value("fit_percent", json()).is_number()
                                ? fmt::format("fit {} %", Or(m, "fit_percent"))
                                : std::string("fit % not recorded");
    lines.push_back(fmt::format("model: G(s) = {} (order {}, {})", FormatTransferFunction(*model),
                                model->order(), fit));
    object["model"] = {{"num", model->num()},
                       {"den", model->den()},
                       {"delay_s", model->delay_s()},
                       {"order", model->order()},
                       {"fit_percent", m.value("fit_percent", json())}};
  } else {
    lines.push_back("model: not recorded in the gains file");
  }
  if (file.contains("ga") && file["ga"].is_object()) {
    const json& ga = file["ga"];
    const json objective = file.contains("objective") && file["objective"].is_object()
                               ? file["objective"]
                               : json::object();
    lines.push_back(fmt::format(
        "tuning: GA population {}, {} generations, crossover {}, mutation {}, selective "
        "pressure {}, seed {}; Ms <= {} ({} loop)",
        Or(ga, "population"), Or(ga, "generations"), Or(ga, "crossover"), Or(ga, "mutation"),
        Or(ga, "selective_pressure"), Or(ga, "seed"), Or(file, "ms_limit"),
        Text(file, "ms_loop", "continuous")));
    lines.push_back(ObjectiveLine(objective));
    object["tuning"] = {{"ga", ga},
                        {"objective", objective},
                        {"ms_limit", file.contains("ms_limit") ? file["ms_limit"] : json()}};
  } else {
    lines.push_back("tuning: not recorded (gains not from identune tune)");
  }
  if (model) {
    const analysis::LoopAnalysis a =
        analysed ? *analysed : analysis::AnalyzeLoop(analysis::Series(g.Feedback(), *model));
    lines.push_back(fmt::format(
        "analysis (continuous loop, exact deadtime): {}, Ms {}, gain margin {}, phase margin "
        "{} deg, delay margin {} s",
        a.nyquist.stable ? "stable" : "UNSTABLE", FormatNumber(a.peaks.Ms),
        FormatOrNone(a.margins.gain_margin), FormatOrNone(a.margins.phase_margin_deg),
        FormatOrNone(a.margins.delay_margin_s)));
    object["analysis"] = {{"stable", a.nyquist.stable},
                          {"Ms", a.peaks.Ms},
                          {"gain_margin", FiniteOrNull(a.margins.gain_margin)},
                          {"phase_margin_deg", FiniteOrNull(a.margins.phase_margin_deg)},
                          {"delay_margin_s", FiniteOrNull(a.margins.delay_margin_s)}};
  }
  if (const auto& k = step.compensator) {
    lines.push_back(fmt::format(
        "dead-zone compensator: u0 {}, dead zone [{}, {}], band w {}; the limits clamp the "
        "applied u after it; {}",
        FormatNumber(k->u0), FormatNumber(k->lower), FormatNumber(k->upper), FormatNumber(k->w),
        design::kLinearPartNote));
    object["compensator"] = {{"u0", k->u0}, {"lower", k->lower}, {"upper", k->upper}, {"w", k->w}};
  }
  const design::MeasurementFilter& filter = g.filter();
  lines.push_back(fmt::format(
      "Ts {} s; continuous gains Kp {}, Ti {} s, Td {} s, b {}, N {}, Tt {} s; limits umin {}, "
      "umax {}{}",
      FormatNumber(step.Ts), FormatNumber(g.Kp()), FormatNumber(g.Ti()), FormatNumber(g.Td()),
      FormatNumber(g.b()), FormatNumber(g.N()), FormatNumber(g.Tt()), FormatFinite(g.umin()),
      FormatFinite(g.umax()),
      filter.order == 0 ? std::string()
                        : fmt::format("; measurement filter of order {}, Tf {} s (N does not act)",
                                      filter.order, FormatNumber(filter.Tf))));
}

}  // namespace

void CheckExportOptions(const ExportOptions& o) {
  Require("Ts", o.Ts);
  Require("umin", o.umin);
  Require("umax", o.umax);
  Require("Tt", o.Tt);
}

ExportStep Export(const GainsDocument& file, const ExportOptions& o,
                  const std::optional<analysis::LoopAnalysis>& analysis) {
  const design::PidGains& read = file.gains;
  const std::string& source = file.source;
  if (!o.Ts && !file.Ts) {
    throw InvalidInput(fmt::format("{}: no 'Ts' in the gains file; give --Ts", source));
  }
  const double Ts = o.Ts ? *o.Ts : *file.Ts;
  std::string note;
  if (o.Ts && file.Ts && *o.Ts != *file.Ts) {
    note = fmt::format(
        "--Ts {} s differs from the gains file's {} s; the discrete "
        "coefficients are computed for {} s (the tuning and its ISE were for {} s)",
        FormatNumber(*o.Ts), FormatNumber(*file.Ts), FormatNumber(*o.Ts), FormatNumber(*file.Ts));
  }
  const auto umin =
      o.umin ? o.umin : (std::isfinite(read.umin()) ? std::optional(read.umin()) : std::nullopt);
  const auto umax =
      o.umax ? o.umax : (std::isfinite(read.umax()) ? std::optional(read.umax()) : std::nullopt);
  const std::optional<double> Tt =
      o.Tt ? o.Tt : (file.has_Tt ? std::optional(read.Tt()) : std::nullopt);
  const design::PidGains g = [&] {
    try {
      return design::PidGains(read.Kp(), read.Ti(), read.Td(), read.b(), read.N(), umin, umax, Tt)
          .WithFilter(read.filter());
    } catch (const InvalidInput& e) {
      throw InvalidInput(fmt::format("{} with the command's limits: {}", source, e.what()));
    }
  }();
  try {
    design::CheckSampleTime(g, Ts);
  } catch (const InvalidInput& e) {
    throw InvalidInput(fmt::format("{}: {}", source, e.what()));
  }
  std::optional<design::InputCompensator> compensator = RecordedCompensator(file);
  if (o.plant_input) {
    std::optional<design::InputCompensator> from_model;
    if (!o.plant_input->IsIdentity()) from_model = design::CompensatorFor(*o.plant_input);
    const auto same = [](const design::InputCompensator& a, const design::InputCompensator& b) {
      return a.u0 == b.u0 && a.lower == b.lower && a.upper == b.upper && a.w == b.w;
    };
    if (compensator && !(from_model && same(*compensator, *from_model))) {
      note += fmt::format(
          "{}the model's input characteristic replaces the gains file's dead-zone "
          "compensator (the tuning and its ISE were for the gains file's)",
          note.empty() ? "" : "; ");
    }
    compensator = from_model;
  }
  ExportStep step{
      g,          design::Discretize(g, Ts), Ts, o.real_type, o.prefix, {}, json::object(), note,
      compensator};
  Describe(file.object, RecordedModel(file), analysis, step);
  return step;
}

ExportStep ExportGainsFile(const std::string& gains, const std::string& model,
                           const ExportOptions& options) {
  ExportOptions o = options;
  if (!model.empty()) o.plant_input = ReadPlantFile(model).input;
  return Export(ParseGainsDocument(ReadFile(gains), gains), o);
}

}  // namespace identune::workflow
