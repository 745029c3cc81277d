// One recording of `identune batch`, as a computation of its own: the options a recording
// runs with (the batch's, with its manifest row's overrides), the plan of a batch source
// (a manifest or a folder) and the recording's results in memory: its summary row and the
// texts of the files batch writes into DIR/ID/. batch.cpp adds the files, the resumption
// (.batch.json), the threads and the progress; the Python module (identune.fleet,
// python/src/bind_fleet.cpp) sends the same computation to Dask workers, so that a fleet
// fitted either way gives the same rows, number for number.
//
//   BatchSettings b = BatchSettingsOf({"--tune", "--ms=1.3"});  // or the CLI's parse
//                                            // (cli/src/commands/batch_options.h)
//   for (const BatchRecording& r : PlanBatch(b, "fleet.csv", "out").recordings) {
//     const RecordingOutputs o = ComputeRecording(b, r, "out/" + r.id);
//     // o.row: the summary row; o.models_json ...: the files' texts ("" where not made)
//   }
#pragma once

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "identune/ident/io_data.h"
#include "identune/ident/model_comparison.h"
#include "identune/workflow/analyze.h"
#include "identune/workflow/export.h"
#include "identune/workflow/fit.h"
#include "identune/workflow/manifest_file.h"
#include "identune/workflow/recording_settings.h"
#include "identune/workflow/tune.h"

namespace identune::workflow {

/// The batch-wide settings every recording starts from.
struct BatchSettings {
  bool tune = false;      ///< --tune: also tune each recording's recommended model
  bool exported = false;  ///< --export: also export the gains (needs --tune)
  RecordingOptions recording;
  std::map<std::string, Step> steps;         ///< each recording option's step, by name
  std::map<std::string, std::string> given;  ///< the options given, by name, as given
};

/// The batch-wide settings of batch's arguments but SOURCE, --out, --jobs and --force
/// ("--tune", "--export", "--NAME=TEXT" for each recording setting, recording_settings.h),
/// checked as batch checks them (identune.fleet's options). @throws InvalidInput in batch's
/// terms ("--ms: must be in [1.0001, 100], got 0.5").
BatchSettings BatchSettingsOf(const std::vector<std::string>& arguments);

/// After the settings are set: checks the fit's options as batch does. @throws InvalidInput
/// in batch's terms.
void CheckBatchSettings(const BatchSettings& b);

/// Whether `step` runs in this batch (the fit always, the tuning with --tune, ...).
bool Runs(const BatchSettings& b, Step step);

/// One recording as it will run.
struct BatchRecording {
  std::string id;
  std::string file;  ///< the path the recording is read from (relative to the current folder)
  RecordingOptions options;
  ident::ComparisonOptions comparison;
  /// The options given for it (the batch's and its row's) of the steps that run, by name,
  /// as texts that the option parses back (`--NAME=TEXT`); the .batch.json key.
  nlohmann::json effective;
};

/// The recording of a manifest row: the batch's options with the row's overrides, each
/// parsed by the option's own declaration, so that a cell means what the flag means.
/// `manifest` names the source in messages; a relative `file` is taken from `base`.
/// Each recording runs on one thread (neither result depends on it).
/// @throws InvalidInput "<manifest>:<line>: column '<name>': ..." for a bad cell.
BatchRecording Prepare(const BatchSettings& b, const workflow::ManifestRow& row,
                       const std::string& manifest, const std::filesystem::path& base);

/// The recordings of a batch source, in order, as `identune batch SOURCE --out OUT` runs
/// them, and the notes it prints (a manifest column of a step that does not run).
struct BatchPlan {
  std::vector<BatchRecording> recordings;
  std::vector<std::string> notes;
};
/// `source`: a manifest CSV, or a folder (every *.csv and *.mat in it, sorted by name, each
/// named by its file name without the extension). `out`: the output folder, refused when it
/// is the recordings' folder (empty: none). @throws InvalidInput, FileError as batch reports
/// them (a bad manifest names its line and column).
BatchPlan PlanBatch(const BatchSettings& b, const std::string& source, const std::string& out);

// ---- the summary ----------------------------------------------------------------------

/// The columns of summary.csv (and the keys of summary.jsonl), in order.
std::vector<std::string> SummaryColumns(bool tune);

/// A summary row: values by column (absent: empty in the CSV, null in the JSONL).
using SummaryRow = nlohmann::json;

/// One row as a line of summary.csv and of summary.jsonl (each without its '\n'): every
/// column in order; numbers in their shortest round-trip form; in the CSV the warnings
/// joined by "; ", in the JSONL a list ([] when absent).
std::string SummaryCsvLine(const SummaryRow& row, const std::vector<std::string>& columns);
std::string SummaryJsonLine(const SummaryRow& row, const std::vector<std::string>& columns);

struct SummaryText {
  std::string csv, jsonl;
};
/// summary.csv (its header first) and summary.jsonl of the rows present, in order.
SummaryText FormatSummary(const std::vector<std::optional<SummaryRow>>& rows, bool tune);

// ---- one recording --------------------------------------------------------------------

/// A recording already in memory (identune.Recording), in place of a file: `name` is its
/// summary's 'file' and names it in messages and models.json; it has no SHA-256.
struct RecordingData {
  ident::IoData data;
  std::string name;
};

/// What batch writes for one recording, and its summary row. A file's text is empty where
/// the recording does not make it (models.json is made by a fit that ran, also one that
/// did not converge; gains.json by a tuning that succeeded; the exports with --export).
// Its implicit noexcept move moves a nlohmann::json, whose move constructor is noexcept
// too but calls an invariant check that clang-tidy 14 cannot prove does not throw.
// NOLINTNEXTLINE(bugprone-exception-escape)
struct RecordingOutputs {
  SummaryRow row;
  bool failed = false;  ///< row["status"] is "failed", with its exit_code and error
  std::string models_json, gains_json, header, header_json;
};

/// The files' names in a recording's folder, as the single commands name them.
inline constexpr const char* kModelsFile = "models.json";
inline constexpr const char* kGainsFile = "gains.json";
inline constexpr const char* kHeaderFile = "pid_gains.h";
inline constexpr const char* kHeaderJsonFile = "pid_gains.json";

/// Computes recording `r` as batch does, writing nothing: what
///   identune fit FILE --out FOLDER/models.json [fit options]
///   identune tune --model FOLDER/models.json --out FOLDER/gains.json [tune options]
///   identune export FOLDER/gains.json --out FOLDER/pid_gains.h [export options]
///   identune export FOLDER/gains.json --format json --out FOLDER/pid_gains.json [...]
/// would write (the tuning starts from the fit in memory, the same doubles as models.json
/// holds), and the summary row. `folder` only names the files where their texts name one
/// another (gains.json's model file, the export's gains file). `sha256`: the file's, for
/// the row, when the caller has it (absent: the file is read to hash it, as batch does).
/// `data`: the recording itself instead of reading r.file (the row's sha256 is null).
/// Never throws for the recording's own failures (unreadable file, bad data, no
/// convergence, no feasible controller): they are the row's status "failed", with the exit
/// code and the one-line message the single command would give.
RecordingOutputs ComputeRecording(const BatchSettings& b, const BatchRecording& r,
                                  const std::filesystem::path& folder,
                                  const std::optional<std::string>& sha256 = std::nullopt,
                                  const RecordingData* data = nullptr);

/// Marks `row` failed with the exit code and message batch gives for the exception `e`
/// (InvalidInput: 2, in batch's flag terms; FileError: 2; anything else: an internal error).
void RecordFailure(SummaryRow& row, std::exception_ptr e);

}  // namespace identune::workflow
