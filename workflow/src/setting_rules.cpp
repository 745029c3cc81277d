#include "identune/workflow/setting_rules.h"

#include <fmt/format.h>

#include <array>
#include <cctype>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "identune/workflow/setting_error.h"
#include "identune/workflow/text_format.h"

namespace identune::workflow {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr NumberRule kPositive{0.0, kInf, true};
constexpr NumberRule kNonNegative{0.0, kInf, false};
constexpr NumberRule In(double lower, double upper) { return {lower, upper, false}; }

// Every number setting of the steps with a rule. Ts is the sample time wherever it is set
// (the recording's, the controller's, the analysis', the export's).
constexpr std::array<std::pair<std::string_view, NumberRule>, 32> kRules = {{
    {"Ts", kPositive},
    // fit (FitSettings)
    {"validation_fraction", In(0.0, 0.9)},
    {"max_delay_s", kNonNegative},
    {"frf_segment", kNonNegative},
    {"orders", In(1, 3)},
    // tune (TuningSettings)
    {"ms_limit", In(1.0001, 100.0)},
    {"population", In(2, 100000)},
    {"generations", In(0, 100000)},
    {"crossover", In(0.0, 1.0)},
    {"mutation", In(0.0, 1.0)},
    {"selective_pressure", In(1.0, 2.0)},
    {"horizon_s", kPositive},
    {"N", kPositive},
    {"b_max", kPositive},
    {"kp_max", kPositive},
    {"ti_max", kPositive},
    {"td_max", kPositive},
    {"mt_limit", {1.0, kInf, false}},
    {"mks_limit", kPositive},
    {"filter_order", In(0, 2)},  // Python's keyword (the CLI's --filter is a choice)
    {"Tf", kPositive},
    {"tf_max", kPositive},
    {"tradeoff_points", In(2, 1000)},
    {"robust_samples", In(0, 1000)},
    {"threads", In(0, 1024)},
    {"order", In(1, 3)},
    // analyze (AnalyzeOptions)
    {"noise_sd", kNonNegative},
    {"load_disturbance_time_s", kNonNegative},
    // export (ExportOptions)
    {"Tt", kPositive},
    {"umin", {-kInf, kInf, false}},
    {"umax", {-kInf, kInf, false}},
    {"load_disturbance", {-kInf, kInf, false}},
}};

}  // namespace

bool NumberRule::Accepts(double value) const {
  if (!std::isfinite(value) || value > upper) return false;
  return lower_open ? value > lower : value >= lower;
}

std::string NumberRule::Text() const {
  if (std::isinf(upper) && std::isinf(lower)) return "finite";
  if (std::isinf(upper)) return (lower_open ? "> " : ">= ") + FormatNumber(lower);
  return "in [" + FormatNumber(lower) + ", " + FormatNumber(upper) + "]";
}

const NumberRule& RuleOf(std::string_view field) {
  for (const auto& [name, rule] : kRules) {
    if (name == field) return rule;
  }
  throw std::out_of_range("no rule for the setting " + std::string(field));
}

std::string Violation(const NumberRule& rule, double value, std::string_view text) {
  if (rule.Accepts(value)) return {};
  return "must be " + rule.Text() + ", got " +
         (text.empty() ? fmt::format("{}", value) : std::string(text));
}

void Require(std::string_view field, double value) {
  std::string why = Violation(RuleOf(field), value);
  if (!why.empty()) throw SettingError(std::string(field), std::move(why));
}

void Require(std::string_view field, const std::optional<double>& value) {
  if (value) Require(field, *value);
}

std::string InSettingTerms(std::string message) {
  // "<Word>Options::" before a field name: drop the qualifier.
  constexpr std::string_view kSuffix = "Options::";
  for (std::size_t at = message.find(kSuffix); at != std::string::npos;
       at = message.find(kSuffix, at)) {
    std::size_t begin = at;
    while (begin > 0 && std::isalnum(static_cast<unsigned char>(message[begin - 1])) != 0) {
      --begin;
    }
    message.erase(begin, at + kSuffix.size() - begin);
    at = begin;
  }
  return message;
}

}  // namespace identune::workflow
