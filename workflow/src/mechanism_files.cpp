#include "identune/workflow/mechanism_files.h"

#include <fmt/format.h>

#include <array>
#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "identune/analysis/error.h"
#include "identune/workflow/json_util.h"
#include "identune/workflow/read_file.h"

namespace identune::workflow {
namespace {

constexpr std::array<const char*, 6> kLengths = {"r1", "r2", "r3", "r4", "r5", "r6"};

double ParseNumber(std::string_view cell, std::string_view source, std::size_t line,
                   const char* column) {
  while (!cell.empty() && (cell.front() == ' ' || cell.front() == '\t')) cell.remove_prefix(1);
  while (!cell.empty() && (cell.back() == ' ' || cell.back() == '\t' || cell.back() == '\r')) {
    cell.remove_suffix(1);
  }
  double value = 0.0;
  const auto r = std::from_chars(cell.data(), cell.data() + cell.size(), value);
  if (r.ec != std::errc() || r.ptr != cell.data() + cell.size() || !std::isfinite(value)) {
    throw InvalidInput(
        fmt::format("{}:{}: column '{}': '{}' is not a finite number", source, line, column, cell));
  }
  return value;
}

}  // namespace

design::MechanismDimensions ParseDimensions(std::string_view text, std::string_view source) {
  const nlohmann::json o = ParseJsonObject(text, source);
  RequireOnlyKeys(o, {"r1", "r2", "r3", "r4", "r5", "r6", "gamma_rad", "pitch_mm", "branch"},
                  source);
  design::MechanismDimensions m;
  double* fields[] = {&m.r1, &m.r2, &m.r3, &m.r4, &m.r5, &m.r6};
  for (std::size_t i = 0; i < kLengths.size(); ++i) {
    *fields[i] = RequireNumber(o, kLengths[i], source);
  }
  if (o.contains("gamma_rad")) m.gamma_rad = RequireNumber(o, "gamma_rad", source);
  if (o.contains("pitch_mm")) m.pitch_mm = RequireNumber(o, "pitch_mm", source);
  if (o.contains("branch")) {
    const auto& b = o["branch"];
    if (!b.is_string() || (b != "leading" && b != "other")) {
      throw InvalidInput(
          fmt::format("{}: key 'branch': expected \"leading\" or \"other\"", source));
    }
    m.other_branch = b == "other";
  }
  ThrowIfInvalid(m, source);
  return m;
}

design::MechanismDimensions ReadDimensionsFile(const std::filesystem::path& path) {
  return ParseDimensions(ReadFile(path), path.string());
}

std::string FormatDimensions(const design::MechanismDimensions& m) {
  const nlohmann::json o = {{"r1", m.r1},
                            {"r2", m.r2},
                            {"r3", m.r3},
                            {"r4", m.r4},
                            {"r5", m.r5},
                            {"r6", m.r6},
                            {"gamma_rad", m.gamma_rad},
                            {"pitch_mm", m.pitch_mm},
                            {"branch", m.other_branch ? "other" : "leading"}};
  return FormatJson(o, 1) + "\n";
}

void ReadBoundsFile(const std::filesystem::path& path, design::SynthesisOptions& options) {
  const std::string source = path.string();
  const nlohmann::json o = ParseJsonObject(ReadFile(path), source);
  RequireOnlyKeys(
      o,
      {"r1", "r2", "r3", "r4", "r5", "r6", "gamma_rad", "gamma_rad_fixed", "pitch_mm", "input_rpm"},
      source);
  auto pair = [&](const char* key) {
    const auto& v = o[key];
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) {
      throw InvalidInput(fmt::format("{}: key '{}': expected [lower, upper]", source, key));
    }
    return design::DimensionBounds{v[0].get<double>(), v[1].get<double>()};
  };
  for (std::size_t i = 0; i < kLengths.size(); ++i) {
    if (o.contains(kLengths[i])) options.bounds[i] = pair(kLengths[i]);
  }
  if (o.contains("gamma_rad")) options.gamma_bounds = pair("gamma_rad");
  if (o.contains("gamma_rad_fixed")) {
    options.gamma_rad = RequireNumber(o, "gamma_rad_fixed", source);
  }
  if (o.contains("pitch_mm")) options.pitch_mm = RequireNumber(o, "pitch_mm", source);
  if (o.contains("input_rpm")) options.input_rpm = RequireNumber(o, "input_rpm", source);
  ThrowIfInvalid(options, source);
}

std::vector<design::SpeedTarget> ReadTargetsFile(const std::filesystem::path& path) {
  const std::string source = path.string();
  std::istringstream lines(ReadFile(path));
  std::string line;
  std::size_t number = 0;
  std::vector<design::SpeedTarget> targets;
  bool header = false;
  while (std::getline(lines, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line.front() == '#') continue;
    const auto comma = line.find(',');
    if (!header) {
      if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
      if (line != "q_rad,screw_rpm") {
        throw InvalidInput(
            fmt::format("{}:{}: expected the header q_rad,screw_rpm", source, number));
      }
      header = true;
      continue;
    }
    if (comma == std::string::npos || line.find(',', comma + 1) != std::string::npos) {
      throw InvalidInput(
          fmt::format("{}:{}: expected two cells, q_rad and screw_rpm", source, number));
    }
    const std::string_view row = line;
    const double q = ParseNumber(row.substr(0, comma), source, number, "q_rad");
    if (q < 0.0 || q > 2.0 * std::numbers::pi) {
      throw InvalidInput(fmt::format("{}:{}: q_rad {} is outside one input revolution [0, 2 pi]",
                                     source, number, q));
    }
    targets.push_back({q, ParseNumber(row.substr(comma + 1), source, number, "screw_rpm")});
  }
  if (!header) throw InvalidInput(fmt::format("{}: empty: expected q_rad,screw_rpm", source));
  return targets;
}

}  // namespace identune::workflow
