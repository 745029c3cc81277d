// Gains files: the refined PID as JSON,
//   {"Kp": 1.5396, "Ti": 0.5203, "Td": 0.01808, "b": 1.6685, "N": 10}
// with optional "umin", "umax", "Tt" (and "Ts", ignored here, kept by the tuner), the
// measurement filter "filter_order": 0, 1 or 2 (absent: 0, none) with its "Tf" [s] > 0
// (null or absent without a filter; refined_pid.h's WithFilter), and for a
// plant with a dead zone or input offset the dead-zone compensator the controller was tuned
// with, "compensator": {"u0", "lower", "upper", "w"} (design/input_compensator.h): it is
// part of the controller (the tuned ISE assumes it, and export writes it into the header),
// taken by `tune` from the model's "input". The
// provenance keys a gains.json from `identune tune` carries (objective, Ms, ga, baselines,
// ...) are accepted and ignored; any other key is refused, so that a misspelt one does not
// silently take its default. The writer of gains.json is gains_json.h.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "identune/analysis/transfer_function.h"
#include "identune/design/input_compensator.h"
#include "identune/design/refined_pid.h"

namespace identune::workflow {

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
/// @throws as ParseGains, also for an invalid "compensator".
GainsDocument ParseGainsDocument(std::string_view text, std::string_view source);
GainsDocument GainsDocumentOf(nlohmann::json object, std::string_view source);

/// The plant the file records ("model": num, den, delay_s), if any.
/// @throws identune::InvalidInput "<source>: key 'model': ..." for an invalid one.
std::optional<analysis::TransferFunction> RecordedModel(const GainsDocument& file);

/// The dead-zone compensator the file records ("compensator"), if any.
/// @throws identune::InvalidInput "<source>: key 'compensator': ..." for an invalid one.
std::optional<design::InputCompensator> RecordedCompensator(const GainsDocument& file);

}  // namespace identune::workflow
