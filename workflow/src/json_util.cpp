#include "identune/workflow/json_util.h"

#include <fmt/format.h>

#include <cmath>
#include <iterator>
#include <string_view>

#include "identune/analysis/error.h"

namespace identune::workflow {

nlohmann::json ParseJsonObject(std::string_view text, std::string_view source) {
  nlohmann::json value;
  try {
    value = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte is 1-based; locate it as a line and column a user can go to.
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i + 1 < e.byte && i < text.size(); ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    std::string what = e.what();
    const auto colon = what.rfind(": ");
    if (colon != std::string::npos) what = what.substr(colon + 2);
    throw InvalidInput(fmt::format("{}:{}:{}: not valid JSON: {}", source, line, column, what));
  } catch (const nlohmann::json::exception& e) {
    // A number beyond the range of a double (1e999) is out_of_range, not a parse error.
    std::string what = e.what();
    const auto bracket = what.find("] ");
    if (bracket != std::string::npos) what = what.substr(bracket + 2);
    throw InvalidInput(fmt::format("{}: not valid JSON: {}", source, what));
  }
  if (!value.is_object()) throw InvalidInput(fmt::format("{}: expected a JSON object", source));
  return value;
}

void RequireOnlyKeys(const nlohmann::json& object, const std::vector<std::string>& allowed,
                     std::string_view source) {
  for (const auto& item : object.items()) {
    bool known = false;
    for (const std::string& key : allowed) known = known || item.key() == key;
    if (!known) {
      throw InvalidInput(fmt::format("{}: unknown key '{}' (expected {})", source, item.key(),
                                     fmt::join(allowed, ", ")));
    }
  }
}

double RequireNumber(const nlohmann::json& object, const std::string& key,
                     std::string_view source) {
  const auto it = object.find(key);
  if (it == object.end()) throw InvalidInput(fmt::format("{}: key '{}' is missing", source, key));
  if (!it->is_number()) {
    throw InvalidInput(fmt::format("{}: key '{}': {} is not a number", source, key, it->dump()));
  }
  const double value = it->get<double>();
  if (!std::isfinite(value)) {
    throw InvalidInput(fmt::format("{}: key '{}': {} is not a finite number", source, key, value));
  }
  return value;
}

int RequireInteger(const nlohmann::json& object, const std::string& key, std::string_view source,
                   int lo, int hi) {
  const double value = RequireNumber(object, key, source);
  if (value != std::floor(value) || value < lo || value > hi) {
    throw InvalidInput(fmt::format("{}: key '{}': {} is not a whole number from {} to {}", source,
                                   key, value, lo, hi));
  }
  return static_cast<int>(value);
}

std::vector<double> RequireNumberArray(const nlohmann::json& object, const std::string& key,
                                       std::string_view source) {
  const auto it = object.find(key);
  if (it == object.end()) throw InvalidInput(fmt::format("{}: key '{}' is missing", source, key));
  if (!it->is_array() || it->empty()) {
    throw InvalidInput(fmt::format("{}: key '{}': expected a non-empty array of numbers, found {}",
                                   source, key, it->dump()));
  }
  std::vector<double> values;
  values.reserve(it->size());
  for (std::size_t i = 0; i < it->size(); ++i) {
    const nlohmann::json& element = (*it)[i];
    if (!element.is_number()) {
      throw InvalidInput(
          fmt::format("{}: key '{}'[{}]: {} is not a number", source, key, i, element.dump()));
    }
    values.push_back(element.get<double>());
  }
  return values;
}

namespace {

void AppendJson(const nlohmann::json& value, int indent, int depth, fmt::memory_buffer& out) {
  const auto append = [&out](std::string_view text) { out.append(text); };
  const auto newline = [&](int level) {
    if (indent < 0) return;
    out.push_back('\n');
    for (int i = 0; i < indent * level; ++i) out.push_back(' ');
  };
  switch (value.type()) {
    case nlohmann::json::value_t::object: {
      if (value.empty()) return append("{}");
      out.push_back('{');
      bool first = true;
      for (const auto& [key, element] : value.items()) {
        if (!first) out.push_back(',');
        first = false;
        newline(depth + 1);
        append(nlohmann::json(key).dump());
        append(indent < 0 ? ":" : ": ");
        AppendJson(element, indent, depth + 1, out);
      }
      newline(depth);
      return append("}");
    }
    case nlohmann::json::value_t::array: {
      if (value.empty()) return append("[]");
      out.push_back('[');
      for (std::size_t i = 0; i < value.size(); ++i) {
        if (i > 0) out.push_back(',');
        newline(depth + 1);
        AppendJson(value[i], indent, depth + 1, out);
      }
      newline(depth);
      return append("]");
    }
    case nlohmann::json::value_t::number_float: {
      const double number = value.get<double>();
      if (!std::isfinite(number)) return append("null");
      fmt::format_to(std::back_inserter(out), "{}", number);
      return;
    }
    default:  // null, boolean, integers, strings: dump's text is already exact
      return append(value.dump());
  }
}

}  // namespace

std::string FormatJson(const nlohmann::json& value, int indent) {
  fmt::memory_buffer out;
  AppendJson(value, indent, 0, out);
  return fmt::to_string(out);
}

nlohmann::json FiniteOrNull(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

nlohmann::json FiniteOrNull(const std::optional<double>& value) {
  return value ? FiniteOrNull(*value) : nlohmann::json(nullptr);
}

}  // namespace identune::workflow
