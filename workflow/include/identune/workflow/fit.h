// The fit step of the workflow (`identune fit`, `run`, `batch` and identune.fit): the
// settings as a user gives them, resolved into the library's options, and the fit with its
// empirical frequency response and notes, returned as typed results. Nothing here parses a
// command line, writes a file or prints; models_file.h turns a FitStep into models.json.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "identune/analysis/process_structure.h"
#include "identune/ident/csv_reader.h"
#include "identune/ident/io_data.h"
#include "identune/ident/model_comparison.h"
#include "identune/ident/spectral_analysis.h"
#include "identune/workflow/choices.h"

namespace identune::workflow {

/// The candidate structures of `fit` and `run`, as typed.
struct StructureSettings {
  /// --structures: "auto", or codes checked at parse time ("P2DZ,P1DI").
  std::vector<std::string> structures = {"auto"};
  /// --orders: the shorthand P{N}D for each N (as before structures existed); given, it
  /// replaces --structures.
  std::vector<int> orders;
  /// --deadzone: auto (a dead zone on the candidates when the data show one), none,
  /// symmetric or asymmetric (every candidate behind a dead zone).
  DeadZoneChoice deadzone = DeadZoneChoice::kAuto;
};

/// The structures to fit, simplest first: --orders' P{N}D, the codes given, or with auto
/// every structure without a zero (P1D, P2D, P3D, P0DI, P1DI, P2DI: ident::AutoCandidates).
/// Duplicates are fitted once.
std::vector<analysis::ProcessStructure> ResolveStructures(const StructureSettings& settings);

/// Whether the candidates are auto's (screened: ComparisonOptions::screen).
bool UsesAuto(const StructureSettings& settings);

/// The dead-zone forms to fit (ComparisonOptions::deadzones): none {kNone}; symmetric
/// {kSymmetric}; asymmetric {kAsymmetric} (symmetric where the data reach one side only);
/// auto `automatic`, the forms ident::AutoCandidates finds for the data.
std::vector<ident::DeadZoneFit> ResolveDeadZones(const StructureSettings& settings,
                                                 const std::vector<ident::DeadZoneFit>& automatic);

/// The options of `fit` that say how a recording is read and fitted (`batch` takes the
/// same): everything but the files, --validate and where the result goes.
struct FitSettings {
  StructureSettings structures;
  double validation_fraction = 0.3;
  std::optional<double> max_delay_s;
  std::string robust_loss = "none";  ///< none, huber:SCALE or cauchy:SCALE
  ident::InitialCondition initial = ident::InitialCondition::kEstimate;
  int frf_segment = 0;
  ident::CsvOptions columns;
};

/// "" when `code` is "auto" or a structure's code, else "'P4D' is not auto or a structure
/// (P1D, P2D, ...)".
std::string StructureViolation(const std::string& code);

/// Checks settings set field by field (Python; the CLI checks each flag by the same rules
/// as it parses): every number by its rule (setting_rules.h) and every structure code.
/// @throws SettingError naming the field.
void CheckFitSettings(const FitSettings& settings);

/// The library's options for `settings`; `validation_files`: the validation data are files
/// of their own (fit --validate), so no tail is held out.
/// @throws SettingError naming the field (robust_loss) or InvalidInput with the library's
/// reason (ComparisonOptions::IsValid) for settings the library refuses.
ident::ComparisonOptions ComparisonOptionsOf(const FitSettings& settings, bool validation_files);

struct FitStep {
  ident::Comparison comparison;
  /// Welch's estimate over every recording; absent when it could not be made (see notes).
  std::optional<ident::EmpiricalFrequencyResponse> empirical;
  /// With `empirical`: each model's agreement with it, in the order of comparison.models.
  std::vector<ident::EstimateAgreement> agreement;
  std::vector<std::string> notes;  ///< e.g. why no empirical frequency response
  /// The data warnings of each recording (ident::Summarize), in the order of `data`.
  std::vector<std::vector<std::string>> data_warnings;
  /// The input the estimate is made from: "u", or the recommended model's v = dz(u).
  std::string empirical_input = "u";
};
/// Fits and compares; the empirical frequency response is of all recordings (Welch
/// segments of `frf_segment`, 0: the resolution rule with the recommended model's
/// response length, ident/spectral_analysis.h).
/// The candidates are `structures` resolved on the data (ResolveStructures, commands.h:
/// auto: every structure without a zero, screened; ident::AutoCandidates).
FitStep FitRecordings(const std::vector<ident::IoData>& data,
                      const std::vector<ident::IoData>& validation,
                      const std::vector<std::string>& files, ident::ComparisonOptions options,
                      const StructureSettings& structures, int frf_segment = 0);

/// What `identune fit FILES [--validate VALIDATE]` computes: the recordings as read (the
/// one reader of fit and batch) and the fit; models_file.h's ModelsContent(result) is what
/// models.json holds. Prints nothing. @throws InvalidInput, FileError as the command
/// reports them.
struct FitFilesResult {
  std::vector<ident::IoData> data;  ///< the estimation recordings, in the order of FILES
  std::vector<std::string> names;   ///< how models.json and messages name them: FILES
  FitStep step;
};
FitFilesResult FitFiles(const std::vector<std::string>& files,
                        const std::vector<std::string>& validate, const FitSettings& settings,
                        const ident::ComparisonOptions& options);
/// FitFiles on recordings already read: `names` name them in messages and models.json
/// (settings.columns is not used).
FitFilesResult FitRecorded(std::vector<ident::IoData> data,
                           const std::vector<ident::IoData>& validation,
                           const std::vector<std::string>& names, const FitSettings& settings,
                           const ident::ComparisonOptions& options);

}  // namespace identune::workflow
