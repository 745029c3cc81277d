#include "model_file.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "atomic_file.h"
#include "identune/analysis/error.h"
#include "json_util.h"

namespace identune::cli {

analysis::TransferFunction ParseModel(std::string_view text, std::string_view source) {
  const nlohmann::json object = ParseJsonObject(text, source);
  RequireOnlyKeys(object, {"num", "den", "delay_s"}, source);
  std::vector<double> num = RequireNumberArray(object, "num", source);
  std::vector<double> den = RequireNumberArray(object, "den", source);
  const double delay_s =
      object.contains("delay_s") ? RequireNumber(object, "delay_s", source) : 0.0;
  try {
    return analysis::TransferFunction(std::move(num), std::move(den), delay_s);
  } catch (const InvalidInput& e) {
    throw InvalidInput(fmt::format("{}: {}", source, e.what()));
  }
}

analysis::TransferFunction ReadModelFile(const std::filesystem::path& path) {
  return ParseModel(ReadFile(path), path.string());
}

std::string FormatModel(const analysis::TransferFunction& g) {
  const nlohmann::json object = {{"num", g.num()}, {"den", g.den()}, {"delay_s", g.delay_s()}};
  return object.dump() + "\n";
}

}  // namespace identune::cli
