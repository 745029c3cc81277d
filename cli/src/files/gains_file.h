// Gains files: the refined PID as JSON,
//   {"Kp": 1.5396, "Ti": 0.5203, "Td": 0.01808, "b": 1.6685, "N": 10}
// with optional "umin", "umax", "Tt" (and "Ts", ignored here, kept by the tuner). The
// provenance keys a gains.json from `identune tune` carries (objective, Ms, ga, baselines,
// ...) are accepted and ignored; any other key is refused, so that a misspelt one does not
// silently take its default.
#pragma once

#include <filesystem>
#include <string_view>

#include "identune/design/refined_pid.h"

namespace identune::cli {

/// @throws identune::InvalidInput naming the file and key; identune::FileError.
design::PidGains ReadGainsFile(const std::filesystem::path& path);
design::PidGains ParseGains(std::string_view text, std::string_view source);

}  // namespace identune::cli
