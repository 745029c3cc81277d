// Gains files: the refined PID as JSON,
//   {"Kp": 1.5396, "Ti": 0.5203, "Td": 0.01808, "b": 1.6685, "N": 10}
// with optional "umin", "umax", "Tt" (and "Ts", ignored here, kept by the tuner). The
// provenance keys a gains.json from `identune tune` carries (objective, Ms, ga, baselines,
// ...) are accepted and ignored; any other key is refused, so that a misspelt one does not
// silently take its default. The writer of gains.json is files/gains_json.h.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "identune/analysis/transfer_function.h"
#include "identune/design/refined_pid.h"

namespace identune::cli {

/// @throws identune::InvalidInput naming the file and key; identune::FileError.
design::PidGains ReadGainsFile(const std::filesystem::path& path);
design::PidGains ParseGains(std::string_view text, std::string_view source);

/// A gains file with what `export` needs beside the gains: its sample time, whether it
/// sets Tt, and the object itself, whose provenance (model, ga, objective) the export
/// records. Built from a file's text, or from the gains.json object `run` has just made.
struct GainsDocument {
  design::PidGains gains;
  std::optional<double> Ts;  ///< "Ts", positive when present
  bool has_Tt = false;       ///< "Tt" given (else the default sqrt(Ti Td))
  nlohmann::json object;
  std::string source;  ///< names the file in messages
};
/// @throws as ParseGains.
GainsDocument ParseGainsDocument(std::string_view text, std::string_view source);
GainsDocument GainsDocumentOf(nlohmann::json object, std::string_view source);

/// The plant the file records ("model": num, den, delay_s), if any.
/// @throws identune::InvalidInput "<source>: key 'model': ..." for an invalid one.
std::optional<analysis::TransferFunction> RecordedModel(const GainsDocument& file);

}  // namespace identune::cli
