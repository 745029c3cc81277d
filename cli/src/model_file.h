// Model files: a transfer function with deadtime as JSON,
//   {"num": [1778], "den": [1, 81.15, 1813], "delay_s": 0.0188}
// "delay_s" may be omitted (no deadtime); any other key is refused so that a misspelt one
// ("theta", "delay") does not silently mean "no deadtime".
#pragma once

#include <filesystem>
#include <string_view>

#include "identune/analysis/transfer_function.h"

namespace identune::cli {

/// @throws identune::InvalidInput with the file and key in the message, e.g.
///   "model.json: key 'den': expected an array of numbers",
///   "model.json: denominator leading coefficient is 0";
///   identune::FileError if the file cannot be read.
analysis::TransferFunction ReadModelFile(const std::filesystem::path& path);

/// The same for text already in memory; `source` names it in messages.
analysis::TransferFunction ParseModel(std::string_view text, std::string_view source);

/// The JSON text of a model file for `g` (full double precision).
std::string FormatModel(const analysis::TransferFunction& g);

}  // namespace identune::cli
