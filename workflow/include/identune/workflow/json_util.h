// Small helpers shared by the JSON readers of the CLI: parse with the error located by
// line and column, and pull typed values out of an object with messages that name the key.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace identune::workflow {

/// @throws identune::InvalidInput "<source>:<line>:<column>: not valid JSON: ..." or
///         "<source>: expected a JSON object".
nlohmann::json ParseJsonObject(std::string_view text, std::string_view source);

/// Refuses keys outside `allowed`, naming the first unknown one and the expected ones.
void RequireOnlyKeys(const nlohmann::json& object, const std::vector<std::string>& allowed,
                     std::string_view source);

/// The number at `key`; @throws naming the key when absent or not a finite number.
double RequireNumber(const nlohmann::json& object, const std::string& key, std::string_view source);

/// The whole number at `key` within [lo, hi]; @throws naming the key when absent, not a
/// number, fractional or out of range (so a huge value never reaches an int conversion).
int RequireInteger(const nlohmann::json& object, const std::string& key, std::string_view source,
                   int lo, int hi);

/// The array of numbers at `key`, non-empty; @throws naming the key and index.
std::vector<double> RequireNumberArray(const nlohmann::json& object, const std::string& key,
                                       std::string_view source);

/// The JSON text of `value`, laid out as nlohmann's dump(indent) lays it out, with every
/// floating-point number in fmt's shortest form that reads back to the same double (dump's
/// Grisu2 round-trips but is not always shortest). Every file identune writes goes through
/// this. A non-finite number is written as null.
std::string FormatJson(const nlohmann::json& value, int indent = -1);

/// The value, or null when it is absent or not finite: results never carry NaN or Inf.
nlohmann::json FiniteOrNull(double value);
nlohmann::json FiniteOrNull(const std::optional<double>& value);

}  // namespace identune::workflow
