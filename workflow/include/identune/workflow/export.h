// The export step of the workflow (`identune export`, `run`, `batch --export` and
// identune.export_c): the gains with the export's limits, their discrete coefficients and
// the provenance the header states. export_file.h formats the C header and its JSON.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "identune/analysis/input_map.h"
#include "identune/analysis/loop_analysis.h"
#include "identune/design/firmware_header.h"
#include "identune/design/input_compensator.h"
#include "identune/design/refined_pid.h"
#include "identune/workflow/gains_file.h"

namespace identune::workflow {

struct ExportOptions {
  std::optional<double> Ts;
  design::RealType real_type = design::RealType::kFloat;
  std::string prefix = "identune";
  std::optional<double> umin, umax, Tt;
  /// A model file's input characteristic (--model): its compensator (CompensatorFor; none
  /// for a linear model) replaces the one the gains file records.
  std::optional<analysis::InputMap> plant_input;
};
/// Checks options set field by field (Python; the CLI checks each flag by the same rules as
/// it parses). @throws SettingError naming the field.
void CheckExportOptions(const ExportOptions& options);

struct ExportStep {
  design::PidGains gains;  ///< with the command's limits
  design::PidCoefficients coefficients;
  double Ts = 0.0;
  design::RealType real_type = design::RealType::kFloat;
  std::string prefix;
  std::vector<std::string> provenance_lines;  ///< the header's comment block
  nlohmann::json provenance;                  ///< the same, for the JSON
  std::string note;                           ///< e.g. "--Ts differs from the gains file's"
  /// The dead-zone compensator the header applies (the gains file's, or --model's).
  std::optional<design::InputCompensator> compensator{};
};
/// `analysis`: the continuous loop's analysis of the gains on the file's model when the
/// caller has it (`run`); otherwise it is computed when the file records the model.
ExportStep Export(const GainsDocument& file, const ExportOptions& options,
                  const std::optional<analysis::LoopAnalysis>& analysis = std::nullopt);
/// What `identune export GAINS [--model MODEL]` exports (MODEL empty: none given); the
/// caller formats it (FormatExportHeader, FormatExportJson). @throws as Export, and
/// FileError when a file cannot be read.
ExportStep ExportGainsFile(const std::string& gains, const std::string& model,
                           const ExportOptions& options);

}  // namespace identune::workflow
