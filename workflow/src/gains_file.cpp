#include "identune/workflow/gains_file.h"

#include <fmt/format.h>

#include <optional>

#include "identune/analysis/error.h"
#include "identune/workflow/json_util.h"
#include "identune/workflow/read_file.h"

namespace identune::workflow {

GainsDocument GainsDocumentOf(nlohmann::json object, std::string_view source) {
  // The tuner's provenance keys (pid_tuner's gains.json) are allowed and ignored here.
  RequireOnlyKeys(object,
                  {"Kp",          "Ti",        "Td",     "b",        "N",         "umin",
                   "umax",        "Tt",        "Ts",     "identune", "objective", "Ms",
                   "ms_limit",    "ms_loop",   "stable", "ga",       "polish",    "active_bounds",
                   "bounds",      "baselines", "model",  "models",   "per_model", "warnings",
                   "compensator", "notes"},
                  source);
  auto optional = [&](const char* key) -> std::optional<double> {
    if (!object.contains(key)) return std::nullopt;
    return RequireNumber(object, key, source);
  };
  const std::optional<double> Ts = optional("Ts");
  if (Ts && !(*Ts > 0.0)) {
    throw InvalidInput(fmt::format("{}: key 'Ts': {} s is not positive", source, *Ts));
  }
  const double Td = optional("Td").value_or(0.0);
  const double b = optional("b").value_or(1.0);
  const double N = optional("N").value_or(10.0);
  try {
    design::PidGains gains(RequireNumber(object, "Kp", source), RequireNumber(object, "Ti", source),
                           Td, b, N, optional("umin"), optional("umax"), optional("Tt"));
    const bool has_Tt = object.contains("Tt");
    GainsDocument document{gains, Ts, has_Tt, std::move(object), std::string(source)};
    RecordedCompensator(document);  // refuses an invalid one when the file is read
    return document;
  } catch (const InvalidInput& e) {
    throw InvalidInput(fmt::format("{}: {}", source, e.what()));
  }
}

GainsDocument ParseGainsDocument(std::string_view text, std::string_view source) {
  return GainsDocumentOf(ParseJsonObject(text, source), source);
}

design::PidGains ParseGains(std::string_view text, std::string_view source) {
  return ParseGainsDocument(text, source).gains;
}

design::PidGains ReadGainsFile(const std::filesystem::path& path) {
  return ParseGains(ReadFile(path), path.string());
}

std::optional<analysis::TransferFunction> RecordedModel(const GainsDocument& file) {
  if (!file.object.contains("model") || !file.object["model"].is_object()) return std::nullopt;
  const nlohmann::json& m = file.object["model"];
  const std::string where = file.source + ": model";
  try {
    return analysis::TransferFunction(RequireNumberArray(m, "num", where),
                                      RequireNumberArray(m, "den", where),
                                      RequireNumber(m, "delay_s", where));
  } catch (const InvalidInput& e) {
    throw InvalidInput(fmt::format("{}: key 'model': {}", file.source, e.what()));
  }
}

std::optional<design::InputCompensator> RecordedCompensator(const GainsDocument& file) {
  if (!file.object.contains("compensator")) return std::nullopt;
  const nlohmann::json& c = file.object["compensator"];
  const std::string where = file.source + ": key 'compensator'";
  if (!c.is_object()) throw InvalidInput(where + ": expected an object {u0, lower, upper, w}");
  RequireOnlyKeys(c, {"u0", "lower", "upper", "w"}, where);
  const design::InputCompensator k{RequireNumber(c, "u0", where), RequireNumber(c, "lower", where),
                                   RequireNumber(c, "upper", where), RequireNumber(c, "w", where)};
  std::string why;
  if (!k.IsValid(&why)) throw InvalidInput(fmt::format("{}: {}", file.source, why));
  return k;
}

}  // namespace identune::workflow
