// Model files: a transfer function with deadtime as JSON,
//   {"num": [1778], "den": [1, 81.15, 1813], "delay_s": 0.0188}
// optionally with the input characteristic in front of it (analysis/input_map.h),
//   "input": {"offset": u0, "deadzone": {"lower": c_lo, "upper": c_hi, "assumed_symmetric": false}}
// "delay_s" and "input" may be omitted (no deadtime; a linear model); any other key is
// refused so that a misspelt one ("theta", "delay") does not silently mean "no deadtime".
// A models.json written by `identune fit` is accepted too: its selected model (the entry
// "selected_model" names, or in older files the one of "selected_order"), or the first
// entry of the requested order.
// The writer of models.json is models_file.h.
#pragma once

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "identune/analysis/input_map.h"
#include "identune/analysis/process_structure.h"
#include "identune/analysis/transfer_function.h"

namespace identune::workflow {

/// @throws identune::InvalidInput with the file and key in the message, e.g.
///   "model.json: key 'den': expected an array of numbers",
///   "model.json: denominator leading coefficient is 0";
///   identune::FileError if the file cannot be read.
/// @param order  with a models.json, the order to take (default: its selected model);
///               with a single model, its order must match when given.
analysis::TransferFunction ReadModelFile(const std::filesystem::path& path,
                                         std::optional<int> order = std::nullopt);

/// The same for text already in memory; `source` names it in messages.
analysis::TransferFunction ParseModel(std::string_view text, std::string_view source,
                                      std::optional<int> order = std::nullopt);

/// A model as the plant a controller drives: the linear part and its input characteristic.
struct Plant {
  analysis::TransferFunction model;
  analysis::InputMap input;  ///< identity for a linear model
};

/// As ReadModelFile, with the model's "input" (offset, dead zone) when it has one.
Plant ReadPlantFile(const std::filesystem::path& path, std::optional<int> order = std::nullopt);
Plant ParsePlant(std::string_view text, std::string_view source,
                 std::optional<int> order = std::nullopt);

/// One model of a model set: its order, transfer function and, from a models.json, the
/// fitted parameters with their standard deviations (names as process_fit.h: K, tau, b0,
/// a2, a1, a0, delay_s; a parameter without a standard deviation is absent from `stddev`).
struct ModelEntry {
  int order = 0;
  analysis::TransferFunction model;
  analysis::InputMap input{};  ///< "input" (offset, dead zone); identity when absent
  /// "structure" ("P2DZ"); absent in a single-model file or an older models.json.
  std::optional<analysis::ProcessStructure> structure{};
  std::map<std::string, double> parameters{}, stddev{};
  /// Fit % on the validation data, else on the estimation data (absent: not recorded).
  std::optional<double> fit_percent{};
  /// The parameters' covariance ("covariance"): its parameter names and the matrix in
  /// their order; empty when the file has none (a failed covariance, or a file written
  /// before models.json carried it).
  std::vector<std::string> covariance_names{};
  std::vector<std::vector<double>> covariance{};
};

/// Every model of a models.json, in file order (fits without a model left out); a single
/// model file gives one entry without parameters. @throws as ReadModelFile.
std::vector<ModelEntry> ReadModelSet(const std::filesystem::path& path);
std::vector<ModelEntry> ParseModelSet(std::string_view text, std::string_view source);

/// The recording's sample time of a models.json ("data": {"Ts_s"}), the natural Ts for a
/// controller of that plant; std::nullopt for a single model file.
std::optional<double> RecordedSampleTime(const std::filesystem::path& path);
std::optional<double> RecordedSampleTime(std::string_view text, std::string_view source);

/// A model file or models.json parsed once, for the readers below that take it (a tuning
/// reads the recording's Ts, the nominal plant and the whole set from one parse).
/// @throws identune::InvalidInput when the text is not a JSON object.
struct ModelDocument {
  nlohmann::json object;
  std::string source;  ///< names it in messages
};
ModelDocument ParseModelDocument(std::string_view text, std::string_view source);
Plant PlantOf(const ModelDocument& document, std::optional<int> order = std::nullopt);
std::vector<ModelEntry> ModelSetOf(const ModelDocument& document);
std::optional<double> RecordedSampleTime(const ModelDocument& document);

/// The JSON text of a model file for `g` (full double precision).
std::string FormatModel(const analysis::TransferFunction& g);

}  // namespace identune::workflow
