#include "files/gains_file.h"

#include <fmt/format.h>

#include <optional>

#include "atomic_file.h"
#include "identune/analysis/error.h"
#include "json_util.h"

namespace identune::cli {

design::PidGains ParseGains(std::string_view text, std::string_view source) {
  const nlohmann::json object = ParseJsonObject(text, source);
  // The tuner's provenance keys (pid_tuner's gains.json) are allowed and ignored here.
  RequireOnlyKeys(object,
                  {"Kp",       "Ti",        "Td",     "b",        "N",         "umin",
                   "umax",     "Tt",        "Ts",     "identune", "objective", "Ms",
                   "ms_limit", "ms_loop",   "stable", "ga",       "polish",    "active_bounds",
                   "bounds",   "baselines", "model",  "models",   "per_model", "warnings"},
                  source);
  auto optional = [&](const char* key) -> std::optional<double> {
    if (!object.contains(key)) return std::nullopt;
    return RequireNumber(object, key, source);
  };
  if (const auto Ts = optional("Ts"); Ts && !(*Ts > 0.0)) {
    throw InvalidInput(fmt::format("{}: key 'Ts': {} s is not positive", source, *Ts));
  }
  const double Td = optional("Td").value_or(0.0);
  const double b = optional("b").value_or(1.0);
  const double N = optional("N").value_or(10.0);
  try {
    return design::PidGains(RequireNumber(object, "Kp", source),
                            RequireNumber(object, "Ti", source), Td, b, N, optional("umin"),
                            optional("umax"), optional("Tt"));
  } catch (const InvalidInput& e) {
    throw InvalidInput(fmt::format("{}: {}", source, e.what()));
  }
}

design::PidGains ReadGainsFile(const std::filesystem::path& path) {
  return ParseGains(ReadFile(path), path.string());
}

}  // namespace identune::cli
