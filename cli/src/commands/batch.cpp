// identune batch: many recordings, one table. Each recording of a manifest (or of a folder)
// is fitted, and with --tune tuned and with --export exported, by the very steps of `fit`,
// `tune` and `export` (ComputeRecording, workflow/batch_recording.h), into DIR/ID/, and summarised
// in DIR/summary.csv and DIR/summary.jsonl. Recordings run in parallel, each on one thread;
// DIR/ID/.batch.json (written last) records what a recording was computed from, so that a rerun
// skips it when nothing changed.
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "atomic_file.h"
#include "batch_options.h"
#include "commands.h"
#include "exit_codes.h"
#include "identune/analysis/error.h"
#include "identune/workflow/json_util.h"
#include "identune/workflow/read_file.h"
#include "identune/workflow/sha256.h"
#include "identune/workflow/text_format.h"
#include "progress_bar.h"

namespace identune::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The record of what a recording's folder was computed from, written last.
constexpr const char* kRecordFile = ".batch.json";

struct BatchOptions {
  std::string source;  // MANIFEST.csv or a folder
  std::string out;
  int jobs = 0;
  bool force = false;
  workflow::BatchSettings settings;  // --tune, --export and the recording options
};

// The column list for --help.
std::string SummaryColumnsHelp() {
  std::string text;
  for (const std::string& c : workflow::SummaryColumns(false)) {
    text += (text.empty() ? "" : ", ") + c;
  }
  return text;
}

// ---- one recording --------------------------------------------------------------------

std::vector<const char*> Outputs(const workflow::BatchSettings& b) {
  std::vector<const char*> outputs = {workflow::kModelsFile};
  if (b.tune) outputs.push_back(workflow::kGainsFile);
  if (b.exported) {
    outputs.push_back(workflow::kHeaderFile);
    outputs.push_back(workflow::kHeaderJsonFile);
  }
  return outputs;
}

struct Outcome {
  bool skipped = false;
  bool failed = false;
};

// The recording's outputs (ComputeRecording, workflow/batch_recording.h) written into DIR/ID/,
// unless .batch.json shows them computed from the same file, SHA-256 and options. A failure is the
// row's status, with the exit code and message the command would give. The recording's summary row
// goes into `row`.
Outcome Process(const BatchOptions& o, const workflow::BatchRecording& r,
                workflow::SummaryRow& row) {
  const workflow::BatchSettings& b = o.settings;
  const fs::path folder = fs::path(o.out) / r.id;
  Outcome outcome;
  json steps = json::array({"fit"});
  if (b.tune) steps.push_back("tune");
  if (b.exported) steps.push_back("export");
  json key = {{"identune", IDENTUNE_VERSION},
              {"file", r.file},
              {"sha256", nullptr},
              {"steps", steps},
              {"options", r.effective}};
  try {
    key["sha256"] = workflow::Sha256Hex(workflow::ReadFile(r.file));
  } catch (const FileError&) {
    row = {{"id", r.id}, {"file", r.file}};
    workflow::RecordFailure(row, std::current_exception());
    outcome.failed = true;
    return outcome;
  }
  const fs::path record = folder / kRecordFile;
  const std::vector<const char*> outputs = Outputs(b);
  if (!o.force && fs::is_regular_file(record)) {
    try {
      const json previous = workflow::ParseJsonObject(workflow::ReadFile(record), record.string());
      const bool complete = std::all_of(outputs.begin(), outputs.end(), [&](const char* f) {
        return fs::is_regular_file(folder / f);
      });
      if (complete && previous.value("key", json()) == key && previous.contains("summary")) {
        row = previous["summary"];
        outcome.skipped = true;
        return outcome;
      }
    } catch (const std::exception&) {
      // An unreadable record is no record: the recording is redone.
    }
  }
  // Redone: the previous record goes first, so that an interrupt leaves no folder that
  // looks finished; then the previous outputs, which a failure now must not leave behind.
  std::error_code ignored;
  fs::remove(record, ignored);
  for (const char* f : {workflow::kModelsFile, workflow::kGainsFile, workflow::kHeaderFile,
                        workflow::kHeaderJsonFile}) {
    fs::remove(folder / f, ignored);
  }
  workflow::RecordingOutputs computed =
      workflow::ComputeRecording(b, r, folder, key["sha256"].get<std::string>());
  row = std::move(computed.row);
  outcome.failed = computed.failed;
  // What the recording made (models.json also of a fit that failed later on).
  try {
    if (!computed.models_json.empty()) fs::create_directories(folder);
    for (const auto& [file, text] : {std::pair{workflow::kModelsFile, &computed.models_json},
                                     std::pair{workflow::kGainsFile, &computed.gains_json},
                                     std::pair{workflow::kHeaderFile, &computed.header},
                                     std::pair{workflow::kHeaderJsonFile, &computed.header_json}}) {
      if (!text->empty()) WriteFileAtomically(folder / file, *text);
    }
  } catch (...) {
    workflow::RecordFailure(row, std::current_exception());
    outcome.failed = true;
  }
  // Last, so that a folder with a record is complete.
  if (!outcome.failed) {
    WriteFileAtomically(record, workflow::FormatJson({{"key", key}, {"summary", row}}, 1) + "\n");
  }
  return outcome;
}

// ---- the batch ------------------------------------------------------------------------

std::string Duration(double seconds) {
  const std::int64_t s = std::llround(seconds);
  if (s >= 3600) return fmt::format("{}h{:02}m", s / 3600, (s / 60) % 60);
  if (s >= 60) return fmt::format("{}m{:02}s", s / 60, s % 60);
  return fmt::format("{}s", s);
}

int RunBatch(const BatchOptions& b) {
  const workflow::BatchPlan plan = workflow::PlanBatch(b.settings, b.source, b.out);
  for (const std::string& note : plan.notes) fmt::print(stderr, "identune: note: {}\n", note);
  const std::vector<workflow::BatchRecording>& recordings = plan.recordings;
  fs::create_directories(b.out);
  const fs::path csv = fs::path(b.out) / "summary.csv", jsonl = fs::path(b.out) / "summary.jsonl";
  const std::size_t total = recordings.size();
  std::vector<std::optional<workflow::SummaryRow>> rows(total);
  std::mutex mutex;  // guards rows, the counts, the summary files, the bar and `error`
  int done = 0, failed = 0, skipped = 0;
  std::exception_ptr error;  // the first failure to write the summary
  ProgressBar bar("batch", static_cast<int>(total));
  const auto start = std::chrono::steady_clock::now();
  auto written = start;
  // The summary of the finished rows, in manifest order (called under the mutex).
  const auto write_summary = [&] {
    const workflow::SummaryText text = workflow::FormatSummary(rows, b.settings.tune);
    WriteFileAtomically(csv, text.csv);
    WriteFileAtomically(jsonl, text.jsonl);
  };
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t i = next++; i < total; i = next++) {
      Outcome outcome;
      workflow::SummaryRow row;
      try {
        outcome = Process(b, recordings[i], row);
      } catch (const std::exception& e) {  // e.g. the record could not be written
        row = {{"id", recordings[i].id},
               {"file", recordings[i].file},
               {"status", "failed"},
               {"exit_code", kInvalidInput},
               {"error", e.what()}};
        outcome.failed = true;
      }
      const std::lock_guard<std::mutex> lock(mutex);
      rows[i] = std::move(row);
      ++done;
      failed += outcome.failed ? 1 : 0;
      skipped += outcome.skipped ? 1 : 0;
      const auto now = std::chrono::steady_clock::now();
      // Rewritten as the batch goes, at most once a second (each rewrite is of every row).
      if (!error && now - written >= std::chrono::seconds(1)) {
        try {
          write_summary();
        } catch (...) {
          error = std::current_exception();
        }
        written = now;
      }
      const double elapsed = std::chrono::duration<double>(now - start).count();
      const int computed = done - skipped;
      std::string status = fmt::format("{} failed", failed);
      if (computed > 0 && done < static_cast<int>(total)) {
        status += ", " + Duration(elapsed / computed * static_cast<double>(total - done)) + " left";
      }
      bar.Update(done, status);
    }
  };
  const auto cores = static_cast<std::size_t>(std::max(1U, std::thread::hardware_concurrency()));
  // At most 64: atomic_file.cpp holds a temporary-file slot for 64 concurrent writers.
  const std::size_t jobs =
      std::min({total, b.jobs > 0 ? static_cast<std::size_t>(b.jobs) : cores, std::size_t{64}});
  {
    std::vector<std::jthread> workers;
    for (std::size_t j = 1; j < jobs; ++j) workers.emplace_back(work);
    work();
  }
  if (error) std::rethrow_exception(error);
  write_summary();
  fmt::print("batch: {} recordings, {} computed, {} skipped (unchanged), {} failed; wrote {}\n",
             total, total - static_cast<std::size_t>(skipped), skipped, failed, csv.string());
  if (failed == 0) return kSuccess;
  for (const std::optional<workflow::SummaryRow>& row : rows) {
    if (row && (*row)["status"] == "failed") {
      fmt::print(stderr, "identune: batch: {}: {}\n", (*row)["id"].get<std::string>(),
                 (*row)["error"].get<std::string>());
    }
  }
  fmt::print(stderr, "identune: batch: {} of {} recordings failed (see {})\n", failed, total,
             csv.string());
  return kInvalidInput;
}

}  // namespace

void AddBatchCommand(CLI::App& app, Action& action) {
  auto b = std::make_shared<BatchOptions>();
  CLI::App* c = app.add_subcommand(
      "batch", "Fit (tune, export) many recordings in parallel and summarise them in one table");
  c->footer(workflow::Wrap(
      "Each recording goes into OUT/ID/, and OUT/summary.csv and OUT/summary.jsonl summarise "
      "them.\n\n"
      "SOURCE is a manifest CSV with a header row: 'id' (the output folder's name: letters, "
      "digits, '.', '_', '-'), 'file' (relative paths are relative to the manifest's folder), "
      "and optionally any of the options below without its dashes (e.g. structures, input, "
      "output, time, data-Ts, max-delay-s, ms, Ts, kp-max, prefix): a non-empty cell sets that "
      "option for its row. Or SOURCE is a folder: every *.csv and *.mat in it, sorted by name, "
      "the id its name without the extension.\n\n"
      "OUT/ID/ holds exactly what the single commands write, byte for byte:\n"
      "  identune fit FILE --out OUT/ID/models.json [fit options]\n"
      "  identune tune --model OUT/ID/models.json --out OUT/ID/gains.json [tune options]\n"
      "  identune export OUT/ID/gains.json --out OUT/ID/pid_gains.h [export options]\n"
      "  identune export OUT/ID/gains.json --format json --out OUT/ID/pid_gains.json [...]\n"
      "with FILE and OUT as the summary's 'file' column and --out give them (fit's --Ts is "
      "--data-Ts here). A rerun into the same OUT skips every recording whose outputs exist "
      "and whose file, SHA-256 and options are unchanged (OUT/ID/.batch.json, written last); "
      "--force redoes all. A failed recording does not stop the others. Exit code 0 when all "
      "succeed, 2 when any failed (the summary says why).\n\n"
      "Summary columns (empty where absent): " +
      SummaryColumnsHelp() +
      "; with --tune also Kp, Ti, Td, b, N, controller_Ts_s, ise (the set-point ISE), Ms, "
      "objective (its name), objective_value, filter_order, Tf, Mt, Mks. Parameters are those "
      "of the selected model (X_sd its standard deviation); warnings are joined by '; '.\n\n" +
      kCandidatesHelp +
      "\n\n"
      "Examples:\n"
      "  identune batch fleet/ --out fleet-out --jobs 2\n"
      "  identune batch fleet.csv --out fleet-out --tune --export --ms 1.3"));
  c->add_option("SOURCE", b->source, "Manifest CSV, or a folder of recordings")->required();
  BeginGroup(*c, "Batch");
  c->add_option(
       "--jobs", b->jobs,
       "Recordings processed in parallel (0: one per core, at most 64); results do not depend "
       "on it")
      ->check(CLI::Range(0, 64))
      ->capture_default_str();
  DeclareBatchSettings(*c, b->settings);
  BeginGroup(*c, kOutputGroup);
  c->add_option("--out", b->out, "Output folder (created; reused by a rerun)")->required();
  c->add_flag("--force", b->force, "Redo every recording, also those unchanged since a run");
  c->callback([&action, b, c] {
    FinishBatchSettings(*c, b->settings);
    action = [b] { return RunBatch(*b); };
  });
}

}  // namespace identune::cli
