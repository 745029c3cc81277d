// The steps of the main job (fit, tune, analyze, export) as functions that return typed
// results: the libraries' structs and the few settings a step resolved. Nothing here is
// text. The files are written from these results by cli/src/files/, the terminal tables
// by cli/src/render/, so that each subcommand and `identune run` share one
// implementation, and `run` hands each step's result to the next in memory.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "commands.h"
#include "files/gains_file.h"
#include "files/model_file.h"
#include "identune/analysis/input_map.h"
#include "identune/analysis/loop_analysis.h"
#include "identune/design/closed_loop.h"
#include "identune/design/firmware_header.h"
#include "identune/design/input_compensator.h"
#include "identune/design/pid_tuner.h"
#include "identune/ident/io_data.h"
#include "identune/ident/model_comparison.h"
#include "identune/ident/spectral_analysis.h"

namespace identune::cli {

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
/// segments of `frf_segment_samples`, 0: the resolution rule with the recommended model's
/// response length, ident/spectral_analysis.h).
/// The candidates are `structures` resolved on the data (ResolveStructures, commands.h:
/// auto: every structure without a zero, screened; ident::AutoCandidates).
FitStep FitRecordings(const std::vector<ident::IoData>& data,
                      const std::vector<ident::IoData>& validation,
                      const std::vector<std::string>& files, ident::ComparisonOptions options,
                      const StructureSettings& structures, int frf_segment_samples = 0);

/// What `identune fit FILES [--validate VALIDATE]` computes: the recordings as read (the
/// one reader of fit and batch), the fit, and the models.json text it writes. Prints
/// nothing. @throws InvalidInput, FileError as the command reports them.
struct FitFilesResult {
  std::vector<ident::IoData> data;  ///< the estimation recordings, in the order of FILES
  FitStep step;
  std::string models_json;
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

/// The tuning settings that `tune` and `run` share (one declaration: AddTuningOptions in
/// commands.h). `tuning` holds the library's options as parsed; Ts and the reference are
/// resolved by ResolveTuning.
struct TuningSettings {
  design::TuningOptions tuning;
  std::string reference = "step";  ///< "step" or a CSV (time,r) at Ts
  bool robust = false;
  int robust_samples = 0;
  bool no_polish = false;
  bool compare_paper = false;
  bool Ts_given = false;  ///< --Ts on the command line (else the recording's)
  bool progress = true;   ///< draw the progress bar (on a terminal)
};

/// The library's options for this tuning: Ts from the command line, else the recording's
/// (`recorded_Ts`, from a models.json), else the default; the reference profile read at
/// that Ts (it sets the horizon); the polish. @throws InvalidInput for invalid settings.
design::TuningOptions ResolveTuning(const TuningSettings& settings,
                                    std::optional<double> recorded_Ts);

/// The plant models a tuning starts from: as a models.json (or a model file) holds them, or
/// as the fit has just produced them (`identune run`).
struct PlantSet {
  std::vector<ModelEntry> entries;     ///< every model, in file order
  analysis::TransferFunction nominal;  ///< the requested order, else the selected one
  std::optional<int> order;            ///< the order asked for (names the nominal model)
  std::optional<double> nominal_fit_percent;
  std::string name;  ///< how gains.json names the model file
  /// The nominal model's input characteristic (dead zone, offset); identity: linear. The
  /// tuning simulates it with its compensator for every model.
  analysis::InputMap input{};
};
/// The models of `comparison` as a models.json written from it holds them (the same
/// doubles: every number is written in round-trip form), comparison.models[index] the
/// nominal one, as `tune --model models.json` reads them: no order asked for (gains.json
/// calls the nominal model "nominal"; set `order` for `tune --order K`'s names).
PlantSet PlantsOf(const ident::Comparison& comparison, std::size_t index, std::string name);

struct BaselineRow {
  std::string key, label;
  std::optional<design::PidGains> gains;  ///< absent: the rule does not apply (note says why)
  std::string note;
  design::LoopPerformance performance;
};

struct TuneStep {
  design::TuningResult result;   ///< feasible or not, and why
  design::TuningOptions tuning;  ///< as resolved (Ts, horizon, reference, polish)
  TuningSettings settings;
  std::vector<analysis::TransferFunction> models;  ///< nominal first
  std::vector<std::string> names;                  ///< of `models`, e.g. "order 2 draw 1"
  std::vector<BaselineRow> baselines;              ///< on the nominal model
  std::vector<std::string> warnings;               ///< the active bounds, what to widen
  std::optional<double> nominal_fit_percent;
  std::string model_name;  ///< gains.json's "model": "file"
  double seconds = 0.0;    ///< the GA's wall-clock time (printed, never written)
};
/// @throws InvalidInput for a plant set the options cannot use (e.g. draws without
/// standard deviations).
TuneStep Tune(const PlantSet& plants, const design::TuningOptions& tuning,
              const TuningSettings& settings);
/// What `identune tune --model MODEL [--order K]` tunes: the plant set read from the model
/// file or models.json, the tuning resolved on its recorded Ts. The caller checks
/// result.IsSolutionUsable() and writes FormatGainsFile(step) (files/gains_json.h).
/// @throws InvalidInput, FileError.
TuneStep TuneModelFile(const std::string& model, std::optional<int> order,
                       const TuningSettings& settings);

struct AnalyzeOptions {
  double Ts = 0.001;
  double horizon_s = 2.0;
  std::string reference;  ///< empty: a unit step over horizon_s
  double noise_sd = 0.0;
  std::uint64_t seed = 1;
  double load_disturbance = 0.0;
  double load_disturbance_time_s = 0.0;
  bool sampled = false;  ///< also the sampled loop at Ts (with a controller)
};
struct AnalyzeStep {
  analysis::TransferFunction plant;
  std::optional<design::PidGains> gains;  ///< absent: L = G
  analysis::LoopAnalysis loop;
  analysis::LoopCurves curves;
  analysis::UltimateGain ultimate;
  std::optional<analysis::LoopAnalysis> sampled;
  std::optional<analysis::LoopCurves> sampled_curves;
  std::optional<design::ClosedLoopResponse> closed;  ///< with a controller
  std::optional<design::ClosedLoopResponse> open;    ///< r/K fed in; absent when K = 0
  double Ts = 0.0;
  double horizon_s = 0.0;  ///< simulated: the reference profile's length when given
  std::string reference;   ///< empty: a unit step
  /// The plant's input characteristic; when it is not the identity the simulated loops run
  /// through it and `compensator`, and the analyses are of the linear part.
  analysis::InputMap input{};
  std::optional<design::InputCompensator> compensator{};
};
/// `input`: the plant's input characteristic (the model file's "input"); the closed loop
/// is simulated with it and `compensator` (the gains file's), or without one given, with
/// CompensatorFor(input) when the map is not the identity.
AnalyzeStep Analyze(const analysis::TransferFunction& plant,
                    const std::optional<design::PidGains>& gains, const AnalyzeOptions& options,
                    const analysis::InputMap& input = {},
                    const std::optional<design::InputCompensator>& compensator = std::nullopt);

/// A response that overflows (an unstable loop, an unstable plant fed open loop) has no
/// step characteristics; it is reported as diverging rather than with infinite numbers.
bool Diverges(const design::ClosedLoopResponse& r);

struct ExportOptions {
  std::optional<double> Ts;
  design::RealType type = design::RealType::kFloat;
  std::string prefix = "identune";
  std::optional<double> umin, umax, Tt;
  /// A model file's input characteristic (--model): its compensator (CompensatorFor; none
  /// for a linear model) replaces the one the gains file records.
  std::optional<analysis::InputMap> plant_input;
};
struct ExportStep {
  design::PidGains gains;  ///< with the command's limits
  design::PidCoefficients coefficients;
  double Ts = 0.0;
  design::RealType type = design::RealType::kFloat;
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

}  // namespace identune::cli
