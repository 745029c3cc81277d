#include "identune/workflow/analysis_file.h"

#include <nlohmann/json.hpp>

#include "identune/workflow/json_util.h"

namespace identune::workflow {
namespace {

using nlohmann::json;

json LoopJson(const analysis::LoopAnalysis& a) {
  const auto& m = a.margins;
  json gain = json::array(), phase = json::array();
  for (const auto& c : m.gain_crossings) {
    gain.push_back({{"frequency_rad_per_s", c.frequency_rad_per_s},
                    {"phase_margin_deg", c.phase_margin_deg},
                    {"delay_margin_s", c.delay_margin_s}});
  }
  for (const auto& c : m.phase_crossings) {
    phase.push_back(
        {{"frequency_rad_per_s", c.frequency_rad_per_s}, {"gain_margin", c.gain_margin}});
  }
  return {{"stable", a.nyquist.stable},
          {"encirclements", a.nyquist.encirclements},
          {"open_loop_rhp_poles", a.nyquist.open_loop_rhp_poles},
          {"closed_loop_rhp_poles",
           a.nyquist.neutral ? json(nullptr) : json(a.nyquist.closed_loop_rhp_poles)},
          {"neutral", a.nyquist.neutral},
          {"Ms", FiniteOrNull(a.peaks.Ms)},
          {"Ms_frequency_rad_per_s", FiniteOrNull(a.peaks.Ms_frequency_rad_per_s)},
          {"Mt", FiniteOrNull(a.peaks.Mt)},
          {"Mt_frequency_rad_per_s", FiniteOrNull(a.peaks.Mt_frequency_rad_per_s)},
          {"largest_listed_gain_margin", analysis::kLargestListedGainMargin},
          {"Mks", FiniteOrNull(a.peaks.Mks)},
          {"Mks_frequency_rad_per_s", FiniteOrNull(a.peaks.Mks_frequency_rad_per_s)},
          {"gain_margin", FiniteOrNull(m.gain_margin)},
          {"gain_margin_db", FiniteOrNull(m.gain_margin_db)},
          {"phase_crossover_rad_per_s", FiniteOrNull(m.phase_crossover_rad_per_s)},
          {"phase_margin_deg", FiniteOrNull(m.phase_margin_deg)},
          {"gain_crossover_rad_per_s", FiniteOrNull(m.gain_crossover_rad_per_s)},
          {"delay_margin_s", FiniteOrNull(m.delay_margin_s)},
          {"crossings", {{"gain", gain}, {"phase", phase}}}};
}

json StepJson(const design::ClosedLoopResponse& r) {
  if (Diverges(r)) return {{"diverges", true}, {"ise", nullptr}, {"iae", nullptr}};
  json step = {{"ise", r.ise},
               {"iae", r.iae},
               {"series", {{"time_s", r.time}, {"r", r.r}, {"y", r.y}, {"u", r.u}, {"e", r.e}}}};
  if (r.step) {
    step["overshoot_percent"] = r.step->overshoot_percent;
    step["rise_time_s"] = FiniteOrNull(r.step->rise_time_s);
    step["settling_time_s"] = FiniteOrNull(r.step->settling_time_s);
  }
  return step;
}

json LoadJson(const LoadResponse& load) {
  const design::ClosedLoopResponse& r = load.response;
  if (Diverges(r)) return {{"diverges", true}, {"ise", nullptr}, {"iae", nullptr}};
  return {{"load", 1.0},
          {"ise", r.ise},
          {"iae", r.iae},
          {"ie", load.ie},
          {"peak_abs_y", load.peak_abs_y},
          {"peak_time_s", load.peak_time_s},
          {"series", {{"time_s", r.time}, {"y", r.y}, {"u", r.u}}}};
}

json CurvesJson(const analysis::LoopCurves& c) {
  return {{"frequency_rad_per_s", c.frequency_rad_per_s},
          {"nyquist_real", c.nyquist_real},
          {"nyquist_imag", c.nyquist_imag},
          {"loop_magnitude_db", c.loop_magnitude_db},
          {"loop_phase_deg", c.loop_phase_deg},
          {"sensitivity_db", c.sensitivity_db},
          {"complementary_sensitivity_db", c.complementary_sensitivity_db}};
}

}  // namespace

std::string FormatAnalysisFile(const AnalyzeStep& a) {
  json root = {{"plant",
                {{"Ku", FiniteOrNull(a.ultimate.Ku)},
                 {"Tu_s", FiniteOrNull(a.ultimate.Tu_s)},
                 {"w180_rad_per_s", FiniteOrNull(a.ultimate.w180_rad_per_s)}}},
               {"loop", LoopJson(a.loop)},
               {"sampled_loop", a.sampled ? LoopJson(*a.sampled) : json(nullptr)}};
  if (a.sampled_curves) root["sampled_curves"] = CurvesJson(*a.sampled_curves);
  root["curves"] = CurvesJson(a.curves);
  json step = a.closed ? StepJson(*a.closed) : json::object();
  step["without_controller"] = a.open ? StepJson(*a.open) : json(nullptr);
  root["step"] = step;
  if (a.load) root["load_response"] = LoadJson(*a.load);
  return FormatJson(root, 1) + "\n";
}

}  // namespace identune::workflow
