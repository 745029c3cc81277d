// The mechanism's files:
//   dimensions  {"r1": 13.29, "r2": 60, "r3": 84.85, "r4": 60, "r5": 175, "r6": 50,
//                "gamma_rad": 0, "pitch_mm": 10, "branch": "leading"}   (mm, rad)
//   bounds      {"r1": [5, 30], ..., "r6": [20, 50], "gamma_rad": [-0.5, 0.5],
//                "gamma_rad_fixed": 0, "pitch_mm": 10, "input_rpm": 60}
//               every key optional (defaults: Eq. 18, gamma fixed at 0, pitch 10, 60 rpm)
//   targets     CSV with header q_rad,screw_rpm: the specified screw speeds at input angles
// Unknown keys are refused; every message names the file, and the key or line.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "identune/design/mechanism.h"
#include "identune/design/mechanism_synthesis.h"

namespace identune::workflow {

design::MechanismDimensions ReadDimensionsFile(const std::filesystem::path& path);
design::MechanismDimensions ParseDimensions(std::string_view text, std::string_view source);
std::string FormatDimensions(const design::MechanismDimensions& m);

/// Fills the bounds, gamma, pitch and input speed of `options` from the file.
void ReadBoundsFile(const std::filesystem::path& path, design::SynthesisOptions& options);

std::vector<design::SpeedTarget> ReadTargetsFile(const std::filesystem::path& path);

}  // namespace identune::workflow
