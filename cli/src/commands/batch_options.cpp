// batch's options on its command line (batch_options.h).
#include "batch_options.h"

#include <cstddef>
#include <map>
#include <stdexcept>
#include <string>

#include "commands.h"
#include "identune/workflow/recording_settings.h"

namespace identune::cli {

std::map<std::string, workflow::Step> DeclareRecordingOptions(CLI::App& c,
                                                              workflow::RecordingOptions& o) {
  const std::size_t own = c.get_options().size();  // the command's own options come first
  AddFitOptions(c, o.fit, "--data-Ts");
  AddTuningOptions(c, o.tuning);
  c.remove_option(c.get_option("--threads"));
  AddExportOptions(c, o.exported);
  // The flags and the settings a manifest's cells are read by name the same options.
  std::map<std::string, workflow::Step> steps;
  const auto options = c.get_options();
  for (std::size_t i = own; i < options.size(); ++i) {
    if (options[i]->get_lnames().empty()) continue;
    const std::string& name = options[i]->get_lnames().front();
    const workflow::RecordingSetting* setting = workflow::FindRecordingSetting(name);
    if (setting == nullptr) throw std::logic_error("batch: --" + name + " has no setting");
    steps.emplace(name, setting->step);
  }
  if (steps.size() != workflow::RecordingSettings().size()) {
    throw std::logic_error("batch: a recording setting has no flag");
  }
  return steps;
}

void DeclareBatchSettings(CLI::App& c, workflow::BatchSettings& b) {
  c.add_flag("--tune", b.tune, "Also tune each recording's recommended model (as tune)");
  c.add_flag("--export", b.exported, "Also export each recording's gains (as export)")
      ->needs(c.get_option("--tune"));
  b.steps = DeclareRecordingOptions(c, b.recording);
}

namespace {

// An option's parsed values as one text ("P1D,P2D" for a list).
std::string ResultText(const CLI::Option& option) {
  std::string text;
  for (const std::string& r : option.results()) text += (text.empty() ? "" : ",") + r;
  return text;
}

}  // namespace

void FinishBatchSettings(const CLI::App& c, workflow::BatchSettings& b) {
  for (const auto& [name, step] : b.steps) {
    const CLI::Option* option = c.get_option("--" + name);
    if (option->count() > 0) b.given[name] = ResultText(*option);
  }
  b.recording.tuning.Ts_given = c.count("--Ts") > 0;
  // Checked before any recording starts (a row's overrides are checked with it), as a
  // usage error.
  ComparisonOptionsOf(b.recording.fit, false, "batch");
  RefuseTuningCombination(b.recording.tuning);
}

}  // namespace identune::cli
