// The settings of one recording of a batch (the fit's, the tuning's and the export's) by
// name: a manifest's column, and batch's flag without its dashes ("ms", "max-delay-s",
// "data-Ts"). Each setting's text is read as its flag reads it, with the same rules and
// words (setting_rules.h, choices.h), so that a cell means what the flag means:
//   RecordingOptions o;
//   const RecordingSetting& s = RecordingSettingNamed("ms");
//   std::string why = s.set(o, "1.3");   // "" : o.tuning.tuning.ms_limit == 1.3
//   why = s.set(o, "0.5");               // "must be in [1.0001, 100], got 0.5"
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "identune/workflow/export.h"
#include "identune/workflow/fit.h"
#include "identune/workflow/tune.h"

namespace identune::workflow {

/// What one recording runs with: the options of fit, tune and export.
struct RecordingOptions {
  FitSettings fit;
  TuningSettings tuning;
  ExportOptions exported;
};

enum class Step { kFit, kTune, kExport };

struct RecordingSetting {
  std::string_view name;  ///< the column (the flag without "--")
  Step step;              ///< the step it is an option of
  /// Sets the setting from its text: "" when it did, else why not ("'soon' is not a
  /// number", "must be >= 0, got -1", "'x' is not one of max, mean").
  std::string (*set)(RecordingOptions& options, const std::string& text);
};

/// Every setting of a recording, in the order batch declares them (fit, tune, export).
const std::vector<RecordingSetting>& RecordingSettings();

/// The setting named `name`, or nullptr.
const RecordingSetting* FindRecordingSetting(std::string_view name);

}  // namespace identune::workflow
