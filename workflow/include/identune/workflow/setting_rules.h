// The rules of the workflow's number settings, once, by the name of the field as the
// settings structs, Python's keywords and the messages spell it ("max_delay_s",
// "population"). The CLI checks its flags with them as it parses (CliRule in
// cli/src/commands/commands.h); the Check functions of fit.h, tune.h, analyze.h and
// export.h check a settings struct given field by field (Python) with the same rules and
// the same words:
//   Require("max_delay_s", -1.0);  // throws SettingError "max_delay_s: must be >= 0, got -1"
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace identune::workflow {

/// A number setting's range: lower < v (lower_open) or lower <= v, and v <= upper; always
/// finite.
struct NumberRule {
  double lower;
  double upper;
  bool lower_open;

  bool Accepts(double value) const;
  /// How the rule reads: "> 0", ">= 0", "in [1.0001, 100]".
  std::string Text() const;
};

/// The rule of the number setting `field`. @throws std::out_of_range for a field that has
/// none (a programming error).
const NumberRule& RuleOf(std::string_view field);

/// "" when `value` keeps `rule`, else "must be >= 0, got -1": the value as `text` spells it
/// when given (the user's own text, on a command line), else in its shortest round-trip
/// form.
std::string Violation(const NumberRule& rule, double value, std::string_view text = {});

/// @throws SettingError(field, Violation(...)) when `value` breaks the rule of `field`. An
/// absent optional value passes.
void Require(std::string_view field, double value);
void Require(std::string_view field, const std::optional<double>& value);

/// `message` with every library option field ("TuningOptions::kp_max", "CsvOptions::Ts")
/// named as a setting ("kp_max", "Ts"): Python's keyword. (The CLI names the flag instead:
/// InFlagTerms, cli/src/flag_names.h.)
std::string InSettingTerms(std::string message);

}  // namespace identune::workflow
