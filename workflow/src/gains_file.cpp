#include "identune/workflow/gains_file.h"

#include <fmt/format.h>

#include <optional>

#include "identune/analysis/error.h"
#include "identune/workflow/json_util.h"
#include "identune/workflow/read_file.h"

namespace identune::workflow {
namespace {

// "filter_order" (absent: 0, none) and, with a filter, its "Tf" [s] > 0; a Tf without a
// filter is refused (it would not act).
design::MeasurementFilter FilterOf(const nlohmann::json& object, std::string_view source) {
  design::MeasurementFilter filter;
  if (object.contains("filter_order")) {
    filter.order = RequireInteger(object, "filter_order", source, 0, 2);
  }
  const bool has_Tf = object.contains("Tf") && !object["Tf"].is_null();
  if (filter.order == 0) {
    if (has_Tf) {
      throw InvalidInput(fmt::format(
          "{}: key 'Tf': a measurement filter's time constant needs 'filter_order' 1 or 2",
          source));
    }
    return filter;
  }
  if (!has_Tf) {
    throw InvalidInput(fmt::format("{}: key 'Tf': filter_order {} needs its time constant [s]",
                                   source, filter.order));
  }
  filter.Tf = RequireNumber(object, "Tf", source);
  if (!(filter.Tf > 0.0)) {
    throw InvalidInput(fmt::format("{}: key 'Tf': {} s is not positive", source, filter.Tf));
  }
  return filter;
}

}  // namespace

GainsDocument GainsDocumentOf(nlohmann::json object, std::string_view source) {
  // The tuner's provenance keys (pid_tuner's gains.json) are allowed and ignored here.
  RequireOnlyKeys(object, {"Kp",       "Ti",           "Td",       "b",         "N",
                           "N_tuned",  "filter_order", "Tf",       "umin",      "umax",
                           "Tt",       "Ts",           "identune", "objective", "Ms",
                           "ms_limit", "Mt",           "Mks",      "mt_limit",  "mks_limit",
                           "ms_loop",  "stable",       "ga",       "polish",    "active_bounds",
                           "bounds",   "baselines",    "model",    "models",    "per_model",
                           "warnings", "compensator",  "notes",    "tradeoff"},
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
  const design::MeasurementFilter filter = FilterOf(object, source);
  try {
    const design::PidGains gains =
        design::PidGains(RequireNumber(object, "Kp", source), RequireNumber(object, "Ti", source),
                         Td, b, N, optional("umin"), optional("umax"), optional("Tt"))
            .WithFilter(filter);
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
