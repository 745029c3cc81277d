#include "identune/workflow/recording_settings.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "identune/workflow/choices.h"
#include "identune/workflow/setting_rules.h"

namespace identune::workflow {
namespace {

// A number as a flag reads it: the whole text, a finite or infinite double.
std::optional<double> NumberOf(const std::string& text) {
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || text.empty()) return std::nullopt;
  return value;
}

std::string NotANumber(const std::string& text) { return "'" + text + "' is not a number"; }

// `text` as a double under `field`'s rule (none: any number).
std::string SetNumber(double& target, const std::string& text, const char* field) {
  const std::optional<double> value = NumberOf(text);
  if (!value) return NotANumber(text);
  if (field != nullptr) {
    std::string why = Violation(RuleOf(field), *value, text);
    if (!why.empty()) return why;
  }
  target = *value;
  return {};
}

std::string SetNumber(std::optional<double>& target, const std::string& text, const char* field) {
  double value = 0.0;
  std::string why = SetNumber(value, text, field);
  if (why.empty()) target = value;
  return why;
}

// An integer: the rule first (as the flag's check runs before the conversion), then whole.
template <typename Int>
std::string SetInteger(Int& target, const std::string& text, const char* field) {
  double number = 0.0;
  std::string why = SetNumber(number, text, field);
  if (!why.empty()) return why;
  Int value{};
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end) return "'" + text + "' is not an integer";
  target = value;
  return {};
}

std::string SetFlag(bool& target, const std::string& text) {
  for (const char* yes : {"true", "1", "yes", "on"}) {
    if (text == yes) return target = true, std::string();
  }
  for (const char* no : {"false", "0", "no", "off"}) {
    if (text == no) return target = false, std::string();
  }
  return "'" + text + "' is not true or false";
}

// N: a number (fixed) or "tune" (TuningOptions::tune_N), as the --N flag reads it.
std::string SetDerivativeFilter(design::TuningOptions& t, const std::string& text) {
  if (text == kTuneN) return t.tune_N = true, std::string();
  if (!NumberOf(text)) return "'" + text + "' is neither a number nor 'tune'";
  std::string why = SetNumber(t.N, text, "N");
  if (why.empty()) t.tune_N = false;
  return why;
}

template <typename E>
std::string SetChoice(E& target, const ChoiceTable<E>& table, const std::string& text) {
  std::string why = ChoiceViolation(table, text);
  if (!why.empty()) return why;
  for (const auto& [name, value] : table) {
    if (name == text) target = value;
  }
  return {};
}

std::vector<std::string> Split(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, ',');) parts.push_back(part);
  return parts;
}

using O = RecordingOptions;

// The columns in the order of batch's declarations: fit (the recording's columns, the
// structures, the fit), tune, export.
const std::vector<RecordingSetting> kSettings = {
    {"time", Step::kFit,
     [](O& o, const std::string& t) { return o.fit.columns.time_column = t, std::string(); }},
    {"input", Step::kFit,
     [](O& o, const std::string& t) { return o.fit.columns.input_column = t, std::string(); }},
    {"output", Step::kFit,
     [](O& o, const std::string& t) { return o.fit.columns.output_column = t, std::string(); }},
    {"data-Ts", Step::kFit,
     [](O& o, const std::string& t) { return SetNumber(o.fit.columns.Ts, t, "Ts"); }},
    {"structures", Step::kFit,
     [](O& o, const std::string& t) {
       std::vector<std::string> codes = Split(t);
       for (const std::string& code : codes) {
         std::string why = StructureViolation(code);
         if (!why.empty()) return why;
       }
       o.fit.structures.structures = std::move(codes);
       return std::string();
     }},
    {"orders", Step::kFit,
     [](O& o, const std::string& t) {
       std::vector<int> orders;
       for (const std::string& part : Split(t)) {
         int order = 0;
         std::string why = SetInteger(order, part, "orders");
         if (!why.empty()) return why;
         orders.push_back(order);
       }
       o.fit.structures.orders = std::move(orders);
       return std::string();
     }},
    {"deadzone", Step::kFit,
     [](O& o, const std::string& t) {
       return SetChoice(o.fit.structures.deadzone, kDeadZoneChoices, t);
     }},
    {"validation-fraction", Step::kFit,
     [](O& o, const std::string& t) {
       return SetNumber(o.fit.validation_fraction, t, "validation_fraction");
     }},
    {"max-delay-s", Step::kFit,
     [](O& o, const std::string& t) { return SetNumber(o.fit.max_delay_s, t, "max_delay_s"); }},
    {"robust-loss", Step::kFit,
     [](O& o, const std::string& t) { return o.fit.robust_loss = t, std::string(); }},
    {"initial", Step::kFit,
     [](O& o, const std::string& t) { return SetChoice(o.fit.initial, kInitialConditions, t); }},
    {"frf-segment", Step::kFit,
     [](O& o, const std::string& t) { return SetInteger(o.fit.frf_segment, t, "frf_segment"); }},
    {"ms", Step::kTune,
     [](O& o, const std::string& t) { return SetNumber(o.tuning.tuning.ms_limit, t, "ms_limit"); }},
    {"mt", Step::kTune,
     [](O& o, const std::string& t) { return SetNumber(o.tuning.tuning.mt_limit, t, "mt_limit"); }},
    {"mks", Step::kTune,
     [](O& o, const std::string& t) {
       return SetNumber(o.tuning.tuning.mks_limit, t, "mks_limit");
     }},
    {"objective", Step::kTune,
     [](O& o, const std::string& t) {
       return SetChoice(o.tuning.tuning.objective, kObjectives, t);
     }},
    {"population", Step::kTune,
     [](O& o, const std::string& t) {
       return SetInteger(o.tuning.tuning.ga.population, t, "population");
     }},
    {"generations", Step::kTune,
     [](O& o, const std::string& t) {
       return SetInteger(o.tuning.tuning.ga.generations, t, "generations");
     }},
    {"crossover", Step::kTune,
     [](O& o, const std::string& t) {
       return SetNumber(o.tuning.tuning.ga.crossover, t, "crossover");
     }},
    {"mutation", Step::kTune,
     [](O& o, const std::string& t) {
       return SetNumber(o.tuning.tuning.ga.mutation, t, "mutation");
     }},
    {"selective-pressure", Step::kTune,
     [](O& o, const std::string& t) {
       return SetNumber(o.tuning.tuning.ga.selective_pressure, t, "selective_pressure");
     }},
    {"seed", Step::kTune,
     [](O& o, const std::string& t) { return SetInteger(o.tuning.tuning.ga.seed, t, nullptr); }},
    {"Ts", Step::kTune,
     [](O& o, const std::string& t) {
       std::string why = SetNumber(o.tuning.tuning.closed_loop.Ts, t, "Ts");
       if (why.empty()) o.tuning.Ts_given = true;
       return why;
     }},
    {"horizon-s", Step::kTune,
     [](O& o, const std::string& t) {
       return SetNumber(o.tuning.tuning.closed_loop.horizon_s, t, "horizon_s");
     }},
    {"reference", Step::kTune,
     [](O& o, const std::string& t) { return o.tuning.reference = t, std::string(); }},
    {"N", Step::kTune,
     [](O& o, const std::string& t) { return SetDerivativeFilter(o.tuning.tuning, t); }},
    {"b-max", Step::kTune,
     [](O& o, const std::string& t) { return SetNumber(o.tuning.tuning.b_max, t, "b_max"); }},
    {"kp-max", Step::kTune,
     [](O& o, const std::string& t) { return SetNumber(o.tuning.tuning.kp_max, t, "kp_max"); }},
    {"ti-max", Step::kTune,
     [](O& o, const std::string& t) { return SetNumber(o.tuning.tuning.ti_max, t, "ti_max"); }},
    {"td-max", Step::kTune,
     [](O& o, const std::string& t) { return SetNumber(o.tuning.tuning.td_max, t, "td_max"); }},
    {"filter", Step::kTune,
     [](O& o, const std::string& t) {
       return SetChoice(o.tuning.tuning.filter_order, kFilterOrders, t);
     }},
    {"tf", Step::kTune,
     [](O& o, const std::string& t) { return SetNumber(o.tuning.tuning.Tf, t, "Tf"); }},
    {"tf-max", Step::kTune,
     [](O& o, const std::string& t) { return SetNumber(o.tuning.tuning.tf_max, t, "tf_max"); }},
    {"ms-loop", Step::kTune,
     [](O& o, const std::string& t) { return SetChoice(o.tuning.tuning.ms_loop, kLoops, t); }},
    {"robust", Step::kTune, [](O& o, const std::string& t) { return SetFlag(o.tuning.robust, t); }},
    {"robust-samples", Step::kTune,
     [](O& o, const std::string& t) {
       return SetInteger(o.tuning.robust_samples, t, "robust_samples");
     }},
    {"robust-objective", Step::kTune,
     [](O& o, const std::string& t) {
       return SetChoice(o.tuning.tuning.robust_objective, kRobustObjectives, t);
     }},
    {"no-polish", Step::kTune,
     [](O& o, const std::string& t) { return SetFlag(o.tuning.no_polish, t); }},
    {"compare-paper", Step::kTune,
     [](O& o, const std::string& t) { return SetFlag(o.tuning.compare_paper, t); }},
    {"tradeoff", Step::kTune,
     [](O& o, const std::string& t) { return SetChoice(o.tuning.tradeoff, kTradeoffs, t); }},
    {"tradeoff-points", Step::kTune,
     [](O& o, const std::string& t) {
       return SetInteger(o.tuning.tradeoff_points, t, "tradeoff_points");
     }},
    {"type", Step::kExport,
     [](O& o, const std::string& t) { return SetChoice(o.exported.real_type, kRealTypes, t); }},
    {"prefix", Step::kExport,
     [](O& o, const std::string& t) { return o.exported.prefix = t, std::string(); }},
    {"umin", Step::kExport,
     [](O& o, const std::string& t) { return SetNumber(o.exported.umin, t, nullptr); }},
    {"umax", Step::kExport,
     [](O& o, const std::string& t) { return SetNumber(o.exported.umax, t, nullptr); }},
    {"Tt", Step::kExport,
     [](O& o, const std::string& t) { return SetNumber(o.exported.Tt, t, "Tt"); }},
};

}  // namespace

const std::vector<RecordingSetting>& RecordingSettings() { return kSettings; }

const RecordingSetting* FindRecordingSetting(std::string_view name) {
  for (const RecordingSetting& s : kSettings) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

}  // namespace identune::workflow
