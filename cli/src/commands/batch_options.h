// batch's recording options on its command line: declared with the very declarations of
// fit, tune and export (so that --help, the defaults and the checks are theirs), and read
// into the workflow's batch settings (workflow/batch_recording.h). A manifest's cells are
// read by name instead (workflow/recording_settings.h); the two name the same options,
// which DeclareRecordingOptions checks on every run.
#pragma once

#include <CLI/CLI.hpp>
#include <map>
#include <string>

#include "identune/workflow/batch_recording.h"

namespace identune::cli {

/// Declares the recording options on `c` (the recording's sample time is --data-Ts, since
/// --Ts is the controller's, as in `run`; each recording runs on one thread, so there is no
/// --threads), and returns the step each option belongs to, by long name without dashes:
/// workflow::RecordingSettings(), which reads a manifest's cells. @throws std::logic_error
/// when the declarations and the settings do not name the same options.
std::map<std::string, workflow::Step> DeclareRecordingOptions(CLI::App& c,
                                                              workflow::RecordingOptions& o);

/// Declares --tune, --export and the recording options on `c` (batch's own options,
/// SOURCE, --out, --jobs and --force, are the caller's).
void DeclareBatchSettings(CLI::App& c, workflow::BatchSettings& b);
/// After `c` parsed: records which options were given, and checks the fit options as a
/// usage error of batch. @throws CLI::ValidationError.
void FinishBatchSettings(const CLI::App& c, workflow::BatchSettings& b);

}  // namespace identune::cli
