// identune batch: many recordings, one table. Each recording of a manifest (or of a folder)
// is fitted, and with --tune tuned and with --export exported, by the very functions of
// `fit`, `tune` and `export` (FitFiles, TuneModelFile, ExportGainsFile in steps.h), into
// DIR/ID/, and summarised in DIR/summary.csv and DIR/summary.jsonl. Recordings run in
// parallel, each on one thread; DIR/ID/.batch.json (written last) records what a
// recording was computed from, so that a rerun skips it when nothing changed.
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "atomic_file.h"
#include "commands.h"
#include "csv_writer.h"
#include "exit_codes.h"
#include "files/export_file.h"
#include "files/gains_json.h"
#include "files/manifest_file.h"
#include "files/models_file.h"
#include "flag_names.h"
#include "identune/analysis/error.h"
#include "json_util.h"
#include "progress_bar.h"
#include "sha256.h"
#include "steps.h"
#include "text_format.h"

namespace identune::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The files of a recording's folder, as the single commands name them.
constexpr const char* kModelsFile = "models.json";
constexpr const char* kGainsFile = "gains.json";
constexpr const char* kHeaderFile = "pid_gains.h";
constexpr const char* kHeaderJsonFile = "pid_gains.json";
constexpr const char* kRecordFile = ".batch.json";

// What one recording runs with: the options of fit, tune and export.
struct RecordingOptions {
  FitSettings fit;
  TuningSettings tuning;
  ExportOptions exported;
};

enum class Step { kFit, kTune, kExport };

// Declares the recording options on `c` (the recording's sample time is --data-Ts, since
// --Ts is the controller's, as in `run`; each recording runs on one thread, so there is no
// --threads), and returns the step each option belongs to, by long name.
std::map<std::string, Step> DeclareRecordingOptions(CLI::App& c, RecordingOptions& o) {
  std::map<std::string, Step> steps;
  std::size_t declared = c.get_options().size();  // the command's own options come first
  const auto claim = [&](Step step) {
    const auto options = c.get_options();
    for (std::size_t i = declared; i < options.size(); ++i) {
      if (!options[i]->get_lnames().empty()) steps.emplace(options[i]->get_lnames().front(), step);
    }
    declared = options.size();
  };
  AddFitOptions(c, o.fit, "--data-Ts");
  claim(Step::kFit);
  AddTuningOptions(c, o.tuning);
  c.remove_option(c.get_option("--threads"));
  claim(Step::kTune);
  AddExportOptions(c, o.exported);
  claim(Step::kExport);
  return steps;
}

struct BatchOptions {
  std::string source;  // MANIFEST.csv or a folder
  std::string out;
  int jobs = 0;
  bool tune = false;
  bool exported = false;
  bool force = false;
  RecordingOptions recording;
  std::map<std::string, Step> steps;         // each recording option's step, by name
  std::map<std::string, std::string> given;  // the options given on the command line
};

// An option's parsed values as one text ("P1D,P2D" for a list).
std::string ResultText(const CLI::Option& option) {
  std::string text;
  for (const std::string& r : option.results()) text += (text.empty() ? "" : ",") + r;
  return text;
}

bool Runs(const BatchOptions& b, Step step) {
  return step == Step::kFit || (step == Step::kTune && b.tune) ||
         (step == Step::kExport && b.exported);
}

// One recording as it will run.
struct Recording {
  std::string id;
  std::string file;  // the path the recording is read from (relative to the current folder)
  RecordingOptions options;
  ident::ComparisonOptions comparison;
  json effective;  // the options that differ from the defaults, by name (the .batch.json key)
};

// The recording of a manifest row: the batch's options with the row's overrides, each parsed
// by the option's own declaration, so that a cell means what the flag means.
Recording Prepare(const BatchOptions& b, const ManifestRow& row, const std::string& manifest,
                  const fs::path& base) {
  Recording r;
  r.id = row.id;
  r.file = fs::path(row.file).is_absolute() ? row.file : (base / row.file).string();
  r.options = b.recording;
  std::map<std::string, std::string> effective = b.given;
  const auto has = [&row](const char* column) {
    return std::any_of(row.options.begin(), row.options.end(),
                       [column](const ManifestCell& c) { return c.column == column; });
  };
  const auto where = [&](const std::string& column) {
    return fmt::format("{}:{}: column '{}'", manifest, row.line, column);
  };
  if (has("structures") && has("orders")) {
    throw InvalidInput(
        fmt::format("{}: excludes column 'orders' (as --structures excludes "
                    "--orders)",
                    where("structures")));
  }
  for (const ManifestCell& cell : row.options) {
    CLI::App app;
    app.set_help_flag();
    DeclareRecordingOptions(app, r.options);
    std::vector<std::string> args = {"--" + cell.column + "=" + cell.value};
    try {
      app.parse(args);
    } catch (const CLI::ParseError& e) {
      throw InvalidInput(fmt::format("{}: {}", where(cell.column), e.what()));
    }
    effective[cell.column] = ResultText(*app.get_option("--" + cell.column));
  }
  // A list of structures replaces the batch's --orders, and the other way round.
  if (has("structures")) {
    r.options.fit.structures.orders.clear();
    effective.erase("orders");
  }
  if (has("orders")) effective.erase("structures");
  if (has("Ts")) r.options.tuning.Ts_given = true;
  try {
    r.comparison = ComparisonOptionsOf(r.options.fit, false, "batch");
  } catch (const CLI::ParseError& e) {
    throw InvalidInput(fmt::format("{}:{}: {}", manifest, row.line, e.what()));
  }
  // One thread per recording: the work is spread over the recordings. Neither result
  // depends on it.
  r.comparison.fit.num_threads = 1;
  r.options.tuning.tuning.ga.threads = 1;
  r.options.tuning.progress = false;
  r.effective = json::object();
  for (const auto& [name, value] : effective) {
    if (Runs(b, b.steps.at(name))) r.effective[name] = value;
  }
  return r;
}

// The rows of a folder: every *.csv and *.mat in it, sorted by name, each named by its file
// name without the extension.
std::vector<ManifestRow> FolderRows(const fs::path& folder) {
  std::vector<fs::path> files;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
    const std::string extension = entry.path().extension().string();
    if (entry.is_regular_file() && (extension == ".csv" || extension == ".mat")) {
      files.push_back(entry.path().filename());
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    throw InvalidInput(
        fmt::format("{}: no recordings (*.csv or *.mat) in the folder", folder.string()));
  }
  std::vector<ManifestRow> rows;
  std::map<std::string, std::string> ids;
  for (const fs::path& file : files) {
    const std::string id = file.stem().string();
    std::string why;
    if (!IsSafeId(id, &why)) {
      throw InvalidInput(fmt::format("{}: the recording's id (its name without the extension): {}",
                                     (folder / file).string(), why));
    }
    if (const auto [first, added] = ids.emplace(id, file.string()); !added) {
      throw InvalidInput(fmt::format("{}: {} and {} have the same id '{}'", folder.string(),
                                     first->second, file.string(), id));
    }
    rows.push_back({0, id, file.string(), {}});
  }
  return rows;
}

// ---- the summary ----------------------------------------------------------------------

// The parameters of every structure (ident/process_fit.h), and the first recording's own.
constexpr std::array<const char*, 14> kParameters = {"K",
                                                     "tau",
                                                     "Tz",
                                                     "b1",
                                                     "b0",
                                                     "a2",
                                                     "a1",
                                                     "a0",
                                                     "delay_s",
                                                     "u0",
                                                     "c_lo",
                                                     "c_hi",
                                                     "output_offset",
                                                     "initial_input_level"};

// The columns of summary.csv (and the keys of summary.jsonl), in order.
std::vector<std::string> SummaryColumns(bool tune) {
  std::vector<std::string> columns = {"id",
                                      "file",
                                      "sha256",
                                      "samples",
                                      "Ts_s",
                                      "status",
                                      "exit_code",
                                      "error",
                                      "selected_structure",
                                      "selected_order",
                                      "selected_model",
                                      "estimation_fit_percent",
                                      "validation_fit_percent"};
  for (const char* p : kParameters) {
    columns.emplace_back(p);
    columns.push_back(std::string(p) + "_sd");
  }
  columns.emplace_back("warnings");
  if (tune) {
    for (const char* c : {"Kp", "Ti", "Td", "b", "N", "controller_Ts_s", "ise", "Ms"}) {
      columns.emplace_back(c);
    }
  }
  return columns;
}

// The column list for --help.
std::string SummaryColumnsHelp() {
  std::string text;
  for (const std::string& c : SummaryColumns(false)) text += (text.empty() ? "" : ", ") + c;
  return text;
}

// A summary row: values by column (absent: empty in the CSV, null in the JSONL).
using SummaryRow = json;

void AddFit(SummaryRow& row, const FitFilesResult& fitted) {
  const ident::IoData& data = fitted.data.front();
  row["samples"] = data.size();
  row["Ts_s"] = FiniteOrNull(data.Ts());
  const ident::Comparison& c = fitted.step.comparison;
  const ident::ModelAssessment& m = c.models[c.selected_index];
  row["selected_structure"] = m.structure.Code();
  row["selected_order"] = m.structure.order();
  row["selected_model"] = ModelName(m);
  row["estimation_fit_percent"] = FiniteOrNull(m.fit_estimation_percent);
  row["validation_fit_percent"] = FiniteOrNull(m.fit_validation_percent);
  for (const ident::Parameter& p : m.fit.parameters) {
    row[p.name] = FiniteOrNull(p.value);
    row[p.name + "_sd"] = FiniteOrNull(p.stddev);
  }
  if (!m.fit.experiments.empty()) {
    const ident::ExperimentFit& first = m.fit.experiments.front();
    row["output_offset"] = FiniteOrNull(first.output_offset);
    row["output_offset_sd"] = FiniteOrNull(first.output_offset_stddev);
    row["initial_input_level"] = FiniteOrNull(first.initial_input_level);
    row["initial_input_level_sd"] = FiniteOrNull(first.initial_input_level_stddev);
  }
  json& warnings = row["warnings"];
  for (const std::string& w : fitted.step.data_warnings.front()) warnings.push_back(w);
  for (const std::string& w : c.warnings) warnings.push_back(w);
}

void AddTuning(SummaryRow& row, const TuneStep& step) {
  const design::PidGains& g = *step.result.gains;
  row["Kp"] = g.Kp();
  row["Ti"] = g.Ti();
  row["Td"] = g.Td();
  row["b"] = g.b();
  row["N"] = g.N();
  row["controller_Ts_s"] = step.tuning.closed_loop.Ts;
  row["ise"] = FiniteOrNull(step.result.objective);
  row["Ms"] = FiniteOrNull(step.result.Ms);
  for (const std::string& w : step.warnings) row["warnings"].push_back(w);
}

// A value as a CSV field: numbers in their shortest round-trip form (as every file identune
// writes them), lists joined by "; ".
std::string CsvValue(const json& value) {
  if (value.is_null()) return {};
  if (value.is_string()) return CsvField(value.get<std::string>());
  if (value.is_array()) {
    std::string text;
    for (const json& v : value) text += (text.empty() ? "" : "; ") + v.get<std::string>();
    return CsvField(text);
  }
  return FormatJson(value);
}

struct SummaryText {
  std::string csv, jsonl;
};

SummaryText FormatSummary(const std::vector<std::optional<SummaryRow>>& rows, bool tune) {
  const std::vector<std::string> columns = SummaryColumns(tune);
  SummaryText text;
  for (std::size_t c = 0; c < columns.size(); ++c) text.csv += (c ? "," : "") + columns[c];
  text.csv += '\n';
  for (const std::optional<SummaryRow>& row : rows) {
    if (!row) continue;
    std::string jsonl = "{";
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const json value = row->contains(columns[c]) ? (*row)[columns[c]] : json();
      text.csv += (c ? "," : "") + CsvValue(value);
      jsonl += fmt::format("{}{}:{}", c ? "," : "", json(columns[c]).dump(),
                           value.is_null() && columns[c] == "warnings" ? "[]" : FormatJson(value));
    }
    text.csv += '\n';
    text.jsonl += jsonl + "}\n";
  }
  return text;
}

// ---- one recording --------------------------------------------------------------------

std::vector<const char*> Outputs(const BatchOptions& b) {
  std::vector<const char*> outputs = {kModelsFile};
  if (b.tune) outputs.push_back(kGainsFile);
  if (b.exported) {
    outputs.push_back(kHeaderFile);
    outputs.push_back(kHeaderJsonFile);
  }
  return outputs;
}

struct Outcome {
  bool skipped = false;
  bool failed = false;
};

// The recording's outputs: what `fit`, `tune` and `export` write, each run alone as
//   identune fit FILE --out DIR/ID/models.json [fit options]
//   identune tune --model DIR/ID/models.json --out DIR/ID/gains.json [tune options]
//   identune export DIR/ID/gains.json --out DIR/ID/pid_gains.h [export options]
//   identune export DIR/ID/gains.json --format json --out DIR/ID/pid_gains.json [...]
// A failure is the row's status, with the exit code and message the command would give.
// The recording's summary row goes into `row`.
Outcome Process(const BatchOptions& b, const Recording& r, SummaryRow& row) {
  const fs::path folder = fs::path(b.out) / r.id;
  Outcome outcome;
  row["id"] = r.id;
  row["file"] = r.file;
  const auto fail = [&](int code, const std::string& message) {
    row["status"] = "failed";
    row["exit_code"] = code;
    row["error"] = message;
    outcome.failed = true;
    return outcome;
  };
  json steps = json::array({"fit"});
  if (b.tune) steps.push_back("tune");
  if (b.exported) steps.push_back("export");
  json key = {{"identune", IDENTUNE_VERSION},
              {"file", r.file},
              {"sha256", nullptr},
              {"steps", steps},
              {"options", r.effective}};
  try {
    key["sha256"] = Sha256Hex(ReadFile(r.file));
  } catch (const FileError& e) {
    return fail(kInvalidInput, e.what());
  }
  row["sha256"] = key["sha256"];
  const fs::path record = folder / kRecordFile;
  const std::vector<const char*> outputs = Outputs(b);
  if (!b.force && fs::is_regular_file(record)) {
    try {
      const json previous = ParseJsonObject(ReadFile(record), record.string());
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
  for (const char* f : {kModelsFile, kGainsFile, kHeaderFile, kHeaderJsonFile}) {
    fs::remove(folder / f, ignored);
  }
  try {
    const std::string models = (folder / kModelsFile).string();
    const FitFilesResult fitted = FitFiles({r.file}, {}, r.options.fit, r.comparison);
    fs::create_directories(folder);
    WriteFileAtomically(models, fitted.models_json);
    AddFit(row, fitted);
    const ident::ModelAssessment& selected =
        fitted.step.comparison.models[fitted.step.comparison.selected_index];
    if (selected.fit.termination != ident::FitTermination::kConvergence) {
      return fail(kNumericalFailure,
                  fmt::format("no model order converged ({})", selected.fit.message));
    }
    if (b.tune) {
      const std::string gains = (folder / kGainsFile).string();
      const TuneStep tuned = TuneModelFile(models, std::nullopt, r.options.tuning);
      if (!tuned.result.IsSolutionUsable()) {
        return fail(kNumericalFailure, InFlagTerms(tuned.result.message, "batch"));
      }
      WriteFileAtomically(gains, FormatGainsFile(tuned));
      AddTuning(row, tuned);
      if (b.exported) {
        const ExportStep exported = ExportGainsFile(gains, "", r.options.exported);
        WriteFileAtomically(folder / kHeaderFile, FormatExportHeader(exported));
        WriteFileAtomically(folder / kHeaderJsonFile, FormatExportJson(exported));
      }
    }
  } catch (const InvalidInput& e) {
    return fail(kInvalidInput, InFlagTerms(e.what(), "batch"));
  } catch (const FileError& e) {
    return fail(kInvalidInput, e.what());
  } catch (const std::exception& e) {
    return fail(kInternalError, fmt::format("internal error: {}", e.what()));
  }
  row["status"] = "ok";
  row["exit_code"] = kSuccess;
  row["error"] = "";
  // Last, so that a folder with a record is complete.
  WriteFileAtomically(record, FormatJson({{"key", key}, {"summary", row}}, 1) + "\n");
  return outcome;
}

// ---- the batch ------------------------------------------------------------------------

std::vector<Recording> Recordings(const BatchOptions& b) {
  const fs::path source = b.source;
  if (fs::is_directory(source)) {
    std::error_code error;
    if (fs::exists(b.out) && fs::equivalent(source, b.out, error)) {
      throw InvalidInput(fmt::format(
          "{}: the output folder is the recordings' folder; give --out another folder", b.out));
    }
    std::vector<Recording> recordings;
    for (const ManifestRow& row : FolderRows(source)) {
      recordings.push_back(Prepare(b, row, source.string(), source));
    }
    return recordings;
  }
  std::vector<std::string> columns;
  for (const auto& [name, step] : b.steps) columns.push_back(name);
  const std::vector<ManifestRow> rows = ParseManifest(ReadFile(source), b.source, columns);
  std::vector<Recording> recordings;
  std::vector<std::string> unused;
  for (const ManifestRow& row : rows) {
    recordings.push_back(Prepare(b, row, b.source, source.parent_path()));
    for (const ManifestCell& cell : row.options) {
      if (!Runs(b, b.steps.at(cell.column)) &&
          std::find(unused.begin(), unused.end(), cell.column) == unused.end()) {
        unused.push_back(cell.column);
      }
    }
  }
  for (const std::string& column : unused) {
    fmt::print(stderr, "identune: note: {}: column '{}' is an option of {}, unused without {}\n",
               b.source, column, b.steps.at(column) == Step::kTune ? "tune" : "export",
               b.steps.at(column) == Step::kTune ? "--tune" : "--export");
  }
  return recordings;
}

std::string Duration(double seconds) {
  const std::int64_t s = std::llround(seconds);
  if (s >= 3600) return fmt::format("{}h{:02}m", s / 3600, (s / 60) % 60);
  if (s >= 60) return fmt::format("{}m{:02}s", s / 60, s % 60);
  return fmt::format("{}s", s);
}

int RunBatch(const BatchOptions& b) {
  const std::vector<Recording> recordings = Recordings(b);
  fs::create_directories(b.out);
  const fs::path csv = fs::path(b.out) / "summary.csv", jsonl = fs::path(b.out) / "summary.jsonl";
  const std::size_t total = recordings.size();
  std::vector<std::optional<SummaryRow>> rows(total);
  std::mutex mutex;  // guards rows, the counts, the summary files, the bar and `error`
  int done = 0, failed = 0, skipped = 0;
  std::exception_ptr error;  // the first failure to write the summary
  ProgressBar bar("batch", static_cast<int>(total));
  const auto start = std::chrono::steady_clock::now();
  auto written = start;
  // The summary of the finished rows, in manifest order (called under the mutex).
  const auto write_summary = [&] {
    const SummaryText text = FormatSummary(rows, b.tune);
    WriteFileAtomically(csv, text.csv);
    WriteFileAtomically(jsonl, text.jsonl);
  };
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t i = next++; i < total; i = next++) {
      Outcome outcome;
      SummaryRow row;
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
  for (const std::optional<SummaryRow>& row : rows) {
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
      "batch",
      "Fit (and with --tune tune, with --export export) many recordings, in parallel, into\n"
      "DIR/ID/ each, and summarise them in DIR/summary.csv and DIR/summary.jsonl.\n"
      "SOURCE is a manifest CSV with a header row: 'id' (the output folder's name: letters,\n"
      "digits, '.', '_', '-'), 'file' (relative paths are relative to the manifest's folder),\n"
      "and optionally any of the options below without its dashes (e.g. structures, input,\n"
      "output, time, data-Ts, max-delay-s, ms, Ts, kp-max, prefix): a non-empty cell sets that\n"
      "option for its row. Or SOURCE is a folder: every *.csv and *.mat in it, sorted by name,\n"
      "the id its name without the extension.\n"
      "DIR/ID/ holds exactly what the single commands write, byte for byte:\n"
      "  identune fit FILE --out DIR/ID/models.json [fit options]\n"
      "  identune tune --model DIR/ID/models.json --out DIR/ID/gains.json [tune options]\n"
      "  identune export DIR/ID/gains.json --out DIR/ID/pid_gains.h [export options]\n"
      "  identune export DIR/ID/gains.json --format json --out DIR/ID/pid_gains.json [...]\n"
      "with FILE and DIR as the summary's 'file' column and --out give them (fit's --Ts is\n"
      "--data-Ts here). A rerun into the same DIR skips every recording whose outputs exist\n"
      "and whose file, SHA-256 and options are unchanged (DIR/ID/.batch.json, written last);\n"
      "--force redoes all. A failed recording does not stop the others. Exit code 0 when all\n"
      "succeed, 2 when any failed (the summary says why).\n"
      "Summary columns (empty where absent): " +
          SummaryColumnsHelp() +
          "; with --tune also Kp, Ti, Td, b, N, controller_Ts_s, ise, Ms. Parameters are those "
          "of the selected model (X_sd its standard deviation); warnings are joined by '; '.");
  c->add_option("SOURCE", b->source, "Manifest CSV, or a folder of recordings")->required();
  c->add_option("--out", b->out, "Output folder (created; reused by a rerun)")->required();
  c->add_option(
       "--jobs", b->jobs,
       "Recordings processed in parallel (0: one per core, at most 64); results do not depend "
       "on it")
      ->check(CLI::Range(0, 64))
      ->capture_default_str();
  c->add_flag("--tune", b->tune, "Also tune each recording's recommended model (as tune)");
  c->add_flag("--export", b->exported, "Also export each recording's gains (as export)")
      ->needs(c->get_option("--tune"));
  c->add_flag("--force", b->force, "Redo every recording, also those unchanged since a run");
  b->steps = DeclareRecordingOptions(*c, b->recording);
  c->callback([&action, b, c] {
    for (const auto& [name, step] : b->steps) {
      const CLI::Option* option = c->get_option("--" + name);
      if (option->count() > 0) b->given[name] = ResultText(*option);
    }
    b->recording.tuning.Ts_given = c->count("--Ts") > 0;
    // Checked before any recording starts (a row's overrides are checked with it).
    ComparisonOptionsOf(b->recording.fit, false, "batch");
    action = [b] { return RunBatch(*b); };
  });
}

}  // namespace identune::cli
