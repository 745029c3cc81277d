#include "identune/workflow/model_file.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "identune/analysis/error.h"
#include "identune/workflow/json_util.h"
#include "identune/workflow/read_file.h"

namespace identune::workflow {

namespace {

// The largest order a models file may name; far above any fitted structure, small enough that a
// fuzzed or corrupted number never overflows an int.
constexpr int kMaxFileOrder = 1000;
// The most models a models file may hold (an index beyond it is refused, never converted).
constexpr std::size_t kMaxFileModels = 100000;

analysis::TransferFunction ModelFromObject(const nlohmann::json& object, std::string_view source) {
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

// "covariance": {"parameters": [names], "matrix": [[numbers]]} (null or absent: none).
// "input": {"offset": u0, "deadzone": {"lower": c_lo, "upper": c_hi, "assumed_symmetric": b}},
// both parts optional (absent or null: no offset, no dead zone).
analysis::InputMap InputFromObject(const nlohmann::json& model, std::string_view where) {
  analysis::InputMap input;
  if (!model.contains("input") || model["input"].is_null()) return input;
  const nlohmann::json& object = model["input"];
  const std::string at = fmt::format("{}: key 'input'", where);
  if (!object.is_object()) throw InvalidInput(fmt::format("{}: expected an object", at));
  RequireOnlyKeys(object, {"offset", "deadzone"}, at);
  if (object.contains("offset") && !object["offset"].is_null()) {
    input.offset = RequireNumber(object, "offset", at);
  }
  if (object.contains("deadzone") && !object["deadzone"].is_null()) {
    const nlohmann::json& dz = object["deadzone"];
    const std::string dz_at = at + ": key 'deadzone'";
    if (!dz.is_object()) throw InvalidInput(fmt::format("{}: expected an object", dz_at));
    RequireOnlyKeys(dz, {"lower", "upper", "assumed_symmetric"}, dz_at);
    analysis::DeadZone zone;
    zone.lower = RequireNumber(dz, "lower", dz_at);
    zone.upper = RequireNumber(dz, "upper", dz_at);
    if (dz.contains("assumed_symmetric")) {
      if (!dz["assumed_symmetric"].is_boolean()) {
        throw InvalidInput(
            fmt::format("{}: key 'assumed_symmetric': expected true or false", dz_at));
      }
      zone.assumed_symmetric = dz["assumed_symmetric"].get<bool>();
    }
    input.deadzone = zone;
  }
  ThrowIfInvalid(input, at);
  return input;
}

// "structure": a code whose order is the entry's "order"; absent or null: none recorded.
std::optional<analysis::ProcessStructure> StructureFromObject(const nlohmann::json& model,
                                                              std::string_view where, int order) {
  if (!model.contains("structure") || model["structure"].is_null()) return std::nullopt;
  const nlohmann::json& code = model["structure"];
  const auto structure =
      code.is_string() ? analysis::ProcessStructure::Parse(code.get<std::string>()) : std::nullopt;
  if (!structure) {
    throw InvalidInput(
        fmt::format("{}: key 'structure': {} is not a process-model structure "
                    "(P1D..P3D, P1DZ..P3DZ, P0DI..P2DI)",
                    where, code.dump()));
  }
  if (structure->order() != order) {
    throw InvalidInput(fmt::format("{}: key 'structure': {} has order {}, not the entry's {}",
                                   where, structure->Code(), structure->order(), order));
  }
  return structure;
}

void ReadCovariance(const nlohmann::json& model, const std::string& where, ModelEntry& entry) {
  if (!model.contains("covariance") || model["covariance"].is_null()) return;
  const nlohmann::json& c = model["covariance"];
  const std::string at = where + ": key 'covariance'";
  if (!c.is_object() || !c.contains("parameters") || !c["parameters"].is_array() ||
      !c.contains("matrix") || !c["matrix"].is_array()) {
    throw InvalidInput(
        fmt::format("{}: expected {{\"parameters\": [...], \"matrix\": [[...]]}}", at));
  }
  for (const auto& name : c["parameters"]) {
    if (!name.is_string()) throw InvalidInput(fmt::format("{}: parameters: expected names", at));
    entry.covariance_names.push_back(name.get<std::string>());
  }
  const std::size_t n = entry.covariance_names.size();
  if (c["matrix"].size() != n) {
    throw InvalidInput(
        fmt::format("{}: matrix: {} rows for {} parameters", at, c["matrix"].size(), n));
  }
  for (const auto& row : c["matrix"]) {
    std::vector<double> values;
    if (row.is_array()) {
      for (const auto& v : row) {
        if (!v.is_number()) break;
        values.push_back(v.get<double>());
      }
    }
    if (values.size() != n) {
      throw InvalidInput(fmt::format("{}: matrix: expected rows of {} numbers", at, n));
    }
    entry.covariance.push_back(std::move(values));
  }
}

// The selected model's JSON object and its location for messages ("f.json: models[1]").
struct SelectedModel {
  nlohmann::json object;
  std::string where;
  bool single = false;  // a {"num", "den", "delay_s"[, "input"]} file
};

SelectedModel SelectModel(const nlohmann::json& object, std::string_view source,
                          std::optional<int> order) {
  if (!object.contains("models")) {
    RequireOnlyKeys(object, {"num", "den", "delay_s", "input"}, source);
    return {object, std::string(source), true};
  }
  const nlohmann::json& models = object["models"];
  if (!models.is_array() || models.empty()) {
    throw InvalidInput(fmt::format("{}: key 'models': expected a non-empty array", source));
  }
  // The recommended entry by index ("selected_model", since a P1D with and without a dead
  // zone share an order); files written before it name only "selected_order".
  if (!order && object.contains("selected_model")) {
    const int last = static_cast<int>(std::min<std::size_t>(models.size(), kMaxFileModels)) - 1;
    const auto index =
        static_cast<std::size_t>(RequireInteger(object, "selected_model", source, 0, last));
    std::string where = fmt::format("{}: models[{}]", source, index);
    if (!models[index].is_object()) {
      throw InvalidInput(fmt::format("{}: expected an object", where));
    }
    return {models[index], std::move(where), false};
  }
  const int wanted =
      order ? *order : RequireInteger(object, "selected_order", source, 0, kMaxFileOrder);
  for (std::size_t i = 0; i < models.size(); ++i) {
    std::string where = fmt::format("{}: models[{}]", source, i);
    if (!models[i].is_object()) throw InvalidInput(fmt::format("{}: expected an object", where));
    if (RequireInteger(models[i], "order", where, 0, kMaxFileOrder) == wanted) {
      return {models[i], std::move(where), false};
    }
  }
  throw InvalidInput(fmt::format("{}: no model of order {}", source, wanted));
}

}  // namespace

analysis::TransferFunction ParseModel(std::string_view text, std::string_view source,
                                      std::optional<int> order) {
  return ParsePlant(text, source, order).model;
}

ModelDocument ParseModelDocument(std::string_view text, std::string_view source) {
  return {ParseJsonObject(text, source), std::string(source)};
}

Plant ParsePlant(std::string_view text, std::string_view source, std::optional<int> order) {
  return PlantOf(ParseModelDocument(text, source), order);
}

Plant PlantOf(const ModelDocument& document, std::optional<int> order) {
  const std::string_view source = document.source;
  const SelectedModel selected = SelectModel(document.object, source, order);
  Plant plant{ModelFromObject(selected.object, selected.where),
              InputFromObject(selected.object, selected.where)};
  if (!selected.single) {  // refuses a structure that contradicts the entry's order
    StructureFromObject(selected.object, selected.where,
                        RequireInteger(selected.object, "order", selected.where, 0, kMaxFileOrder));
  }
  if (selected.single && order && *order != plant.model.order()) {
    throw InvalidInput(fmt::format("{}: the model has order {}, not the requested {}", source,
                                   plant.model.order(), *order));
  }
  return plant;
}

Plant ReadPlantFile(const std::filesystem::path& path, std::optional<int> order) {
  return ParsePlant(ReadFile(path), path.string(), order);
}

analysis::TransferFunction ReadModelFile(const std::filesystem::path& path,
                                         std::optional<int> order) {
  return ParseModel(ReadFile(path), path.string(), order);
}

std::vector<ModelEntry> ReadModelSet(const std::filesystem::path& path) {
  return ParseModelSet(ReadFile(path), path.string());
}

std::vector<ModelEntry> ParseModelSet(std::string_view text, std::string_view source) {
  return ModelSetOf(ParseModelDocument(text, source));
}

std::vector<ModelEntry> ModelSetOf(const ModelDocument& document) {
  const nlohmann::json& object = document.object;
  const std::string_view source = document.source;
  if (!object.contains("models")) {
    Plant plant = PlantOf(document);
    ModelEntry entry{plant.model.order(), std::move(plant.model), plant.input};
    return {std::move(entry)};
  }
  PlantOf(document);  // validates the selected model and the array's shape
  std::vector<ModelEntry> entries;
  const nlohmann::json& models = object["models"];
  for (std::size_t i = 0; i < models.size(); ++i) {
    const std::string where = fmt::format("{}: models[{}]", source, i);
    if (!models[i].is_object()) throw InvalidInput(fmt::format("{}: expected an object", where));
    if (models[i].contains("num") && models[i]["num"].is_null()) continue;  // a failed fit
    ModelEntry entry{RequireInteger(models[i], "order", where, 0, kMaxFileOrder),
                     ModelFromObject(models[i], where), InputFromObject(models[i], where)};
    entry.structure = StructureFromObject(models[i], where, entry.order);
    if (models[i].contains("fit_percent") && models[i]["fit_percent"].is_object()) {
      for (const char* which : {"estimation", "validation"}) {
        const auto& v = models[i]["fit_percent"].value(which, nlohmann::json());
        if (v.is_number()) entry.fit_percent = v.get<double>();
      }
    }
    for (const char* key : {"parameters", "stddev"}) {
      if (!models[i].contains(key) || !models[i][key].is_object()) continue;
      for (const auto& [name, value] : models[i][key].items()) {
        if (value.is_number() && std::isfinite(value.get<double>())) {
          (std::string(key) == "parameters" ? entry.parameters : entry.stddev)[name] =
              value.get<double>();
        }
      }
    }
    ReadCovariance(models[i], where, entry);
    entries.push_back(std::move(entry));
  }
  return entries;
}

std::optional<double> RecordedSampleTime(const std::filesystem::path& path) {
  return RecordedSampleTime(ReadFile(path), path.string());
}

std::optional<double> RecordedSampleTime(std::string_view text, std::string_view source) {
  return RecordedSampleTime(ParseModelDocument(text, source));
}

std::optional<double> RecordedSampleTime(const ModelDocument& document) {
  const nlohmann::json& object = document.object;
  const std::string_view source = document.source;
  if (!object.contains("data") || !object["data"].is_object()) return std::nullopt;
  const double Ts = RequireNumber(object["data"], "Ts_s", std::string(source) + ": data");
  if (!(Ts > 0.0)) {
    throw InvalidInput(fmt::format("{}: data: key 'Ts_s': {} is not positive", source, Ts));
  }
  return Ts;
}

std::string FormatModel(const analysis::TransferFunction& g) {
  const nlohmann::json object = {{"num", g.num()}, {"den", g.den()}, {"delay_s", g.delay_s()}};
  return FormatJson(object) + "\n";
}

}  // namespace identune::workflow
