// One recording of `identune batch` (batch_recording.h): its options, the plan of a
// source, its computation in memory and its summary row.
#include "batch_recording.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <exception>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "atomic_file.h"
#include "csv_writer.h"
#include "exit_codes.h"
#include "flag_names.h"
#include "identune/analysis/error.h"
#include "identune/ident/process_fit.h"
#include "identune/workflow/analyze.h"
#include "identune/workflow/export.h"
#include "identune/workflow/export_file.h"
#include "identune/workflow/fit.h"
#include "identune/workflow/gains_file.h"
#include "identune/workflow/gains_json.h"
#include "identune/workflow/json_util.h"
#include "identune/workflow/manifest_file.h"
#include "identune/workflow/models_file.h"
#include "identune/workflow/read_file.h"
#include "identune/workflow/text_format.h"
#include "identune/workflow/tune.h"
#include "sha256.h"

namespace identune::cli {

namespace fs = std::filesystem;
using nlohmann::json;

std::map<std::string, Step> DeclareRecordingOptions(CLI::App& c, RecordingOptions& o) {
  const std::size_t own = c.get_options().size();  // the command's own options come first
  AddFitOptions(c, o.fit, "--data-Ts");
  AddTuningOptions(c, o.tuning);
  c.remove_option(c.get_option("--threads"));
  AddExportOptions(c, o.exported);
  // The flags and the settings a manifest's cells are read by name the same options.
  std::map<std::string, Step> steps;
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

void DeclareBatchSettings(CLI::App& c, BatchSettings& b) {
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

void FinishBatchSettings(const CLI::App& c, BatchSettings& b) {
  for (const auto& [name, step] : b.steps) {
    const CLI::Option* option = c.get_option("--" + name);
    if (option->count() > 0) b.given[name] = ResultText(*option);
  }
  b.recording.tuning.Ts_given = c.count("--Ts") > 0;
  // Checked before any recording starts (a row's overrides are checked with it).
  ComparisonOptionsOf(b.recording.fit, false, "batch");
}

bool Runs(const BatchSettings& b, Step step) {
  return step == Step::kFit || (step == Step::kTune && b.tune) ||
         (step == Step::kExport && b.exported);
}

BatchRecording Prepare(const BatchSettings& b, const workflow::ManifestRow& row,
                       const std::string& manifest, const fs::path& base) {
  BatchRecording r;
  r.id = row.id;
  r.file = fs::path(row.file).is_absolute() ? row.file : (base / row.file).string();
  r.options = b.recording;
  std::map<std::string, std::string> effective = b.given;
  const auto has = [&row](const char* column) {
    return std::any_of(row.options.begin(), row.options.end(),
                       [column](const workflow::ManifestCell& c) { return c.column == column; });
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
  // Each cell read as its flag reads it (workflow/recording_settings.h).
  for (const workflow::ManifestCell& cell : row.options) {
    const std::string why = workflow::FindRecordingSetting(cell.column)->set(r.options, cell.value);
    if (!why.empty()) {
      throw InvalidInput(fmt::format("{}: --{}: {}", where(cell.column), cell.column, why));
    }
    effective[cell.column] = cell.value;
  }
  // A list of structures replaces the batch's --orders, and the other way round.
  if (has("structures")) {
    r.options.fit.structures.orders.clear();
    effective.erase("orders");
  }
  if (has("orders")) effective.erase("structures");
  try {
    r.comparison = ComparisonOptionsOf(r.options.fit, false, "batch");
  } catch (const CLI::ParseError& e) {
    throw InvalidInput(fmt::format("{}:{}: {}", manifest, row.line, e.what()));
  }
  // One thread per recording: the work is spread over the recordings. Neither result
  // depends on it.
  r.comparison.fit.num_threads = 1;
  r.options.tuning.tuning.ga.threads = 1;
  r.effective = json::object();
  for (const auto& [name, value] : effective) {
    if (Runs(b, b.steps.at(name))) r.effective[name] = value;
  }
  return r;
}

namespace {

// The rows of a folder: every *.csv and *.mat in it, sorted by name, each named by its file
// name without the extension.
std::vector<workflow::ManifestRow> FolderRows(const fs::path& folder) {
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
  std::vector<workflow::ManifestRow> rows;
  std::map<std::string, std::string> ids;
  for (const fs::path& file : files) {
    const std::string id = file.stem().string();
    std::string why;
    if (!workflow::IsSafeId(id, &why)) {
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

}  // namespace

BatchPlan PlanBatch(const BatchSettings& b, const std::string& source_text,
                    const std::string& out) {
  const fs::path source = source_text;
  BatchPlan plan;
  if (fs::is_directory(source)) {
    std::error_code error;
    if (!out.empty() && fs::exists(out) && fs::equivalent(source, out, error)) {
      throw InvalidInput(fmt::format(
          "{}: the output folder is the recordings' folder; give --out another folder", out));
    }
    for (const workflow::ManifestRow& row : FolderRows(source)) {
      plan.recordings.push_back(Prepare(b, row, source.string(), source));
    }
    return plan;
  }
  std::vector<std::string> columns;
  for (const auto& [name, step] : b.steps) columns.push_back(name);
  const std::vector<workflow::ManifestRow> rows =
      workflow::ParseManifest(workflow::ReadFile(source), source_text, columns);
  std::vector<std::string> unused;
  for (const workflow::ManifestRow& row : rows) {
    plan.recordings.push_back(Prepare(b, row, source_text, source.parent_path()));
    for (const workflow::ManifestCell& cell : row.options) {
      if (!Runs(b, b.steps.at(cell.column)) &&
          std::find(unused.begin(), unused.end(), cell.column) == unused.end()) {
        unused.push_back(cell.column);
      }
    }
  }
  for (const std::string& column : unused) {
    const bool tune = b.steps.at(column) == Step::kTune;
    plan.notes.push_back(fmt::format("{}: column '{}' is an option of {}, unused without {}",
                                     source_text, column, tune ? "tune" : "export",
                                     tune ? "--tune" : "--export"));
  }
  return plan;
}

// ---- the summary ----------------------------------------------------------------------

namespace {

// The parameters of every structure (ident/process_fit.h), and the first recording's own.
std::vector<std::string> Parameters() {
  std::vector<std::string> names = ident::ProcessParameterNames();
  names.insert(names.end(), {"output_offset", "initial_input_level"});
  return names;
}

}  // namespace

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
  for (const std::string& p : Parameters()) {
    columns.push_back(p);
    columns.push_back(p + "_sd");
  }
  columns.emplace_back("warnings");
  if (tune) {
    for (const char* c : {"Kp", "Ti", "Td", "b", "N", "controller_Ts_s", "ise", "Ms"}) {
      columns.emplace_back(c);
    }
  }
  return columns;
}

namespace {

json ValueAt(const SummaryRow& row, const std::string& column) {
  return row.contains(column) ? row[column] : json();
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
  return workflow::FormatJson(value);
}

}  // namespace

std::string SummaryCsvLine(const SummaryRow& row, const std::vector<std::string>& columns) {
  std::string line;
  for (std::size_t c = 0; c < columns.size(); ++c) {
    line += (c ? "," : "") + CsvValue(ValueAt(row, columns[c]));
  }
  return line;
}

std::string SummaryJsonLine(const SummaryRow& row, const std::vector<std::string>& columns) {
  std::string line = "{";
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const json value = ValueAt(row, columns[c]);
    line += fmt::format(
        "{}{}:{}", c ? "," : "", json(columns[c]).dump(),
        value.is_null() && columns[c] == "warnings" ? "[]" : workflow::FormatJson(value));
  }
  return line + "}";
}

SummaryText FormatSummary(const std::vector<std::optional<SummaryRow>>& rows, bool tune) {
  const std::vector<std::string> columns = SummaryColumns(tune);
  SummaryText text;
  for (std::size_t c = 0; c < columns.size(); ++c) text.csv += (c ? "," : "") + columns[c];
  text.csv += '\n';
  for (const std::optional<SummaryRow>& row : rows) {
    if (!row) continue;
    text.csv += SummaryCsvLine(*row, columns) + '\n';
    text.jsonl += SummaryJsonLine(*row, columns) + '\n';
  }
  return text;
}

// ---- one recording --------------------------------------------------------------------

namespace {

void AddFit(SummaryRow& row, const workflow::FitFilesResult& fitted) {
  const ident::IoData& data = fitted.data.front();
  row["samples"] = data.size();
  row["Ts_s"] = workflow::FiniteOrNull(data.Ts());
  const ident::Comparison& c = fitted.step.comparison;
  const ident::ModelAssessment& m = c.models[c.selected_index];
  row["selected_structure"] = m.structure.Code();
  row["selected_order"] = m.structure.order();
  row["selected_model"] = workflow::ModelName(m);
  row["estimation_fit_percent"] = workflow::FiniteOrNull(m.fit_estimation_percent);
  row["validation_fit_percent"] = workflow::FiniteOrNull(m.fit_validation_percent);
  for (const workflow::ReportedParameter& p : workflow::ReportedParameters(m)) {
    row[p.name] = workflow::FiniteOrNull(p.value);
    row[p.name + "_sd"] = workflow::FiniteOrNull(p.stddev);
  }
  json& warnings = row["warnings"];
  for (const std::string& w : fitted.step.data_warnings.front()) warnings.push_back(w);
  for (const std::string& w : c.warnings) warnings.push_back(InFlagTerms(w, "batch"));
}

void AddTuning(SummaryRow& row, const workflow::TuneStep& step) {
  const design::PidGains& g = *step.result.gains;
  row["Kp"] = g.Kp();
  row["Ti"] = g.Ti();
  row["Td"] = g.Td();
  row["b"] = g.b();
  row["N"] = g.N();
  row["controller_Ts_s"] = step.tuning.closed_loop.Ts;
  row["ise"] = workflow::FiniteOrNull(step.result.objective);
  row["Ms"] = workflow::FiniteOrNull(step.result.Ms);
  for (const std::string& w : step.warnings) row["warnings"].push_back(InFlagTerms(w, "batch"));
}

void Fail(SummaryRow& row, int code, const std::string& message) {
  row["status"] = "failed";
  row["exit_code"] = code;
  row["error"] = message;
}

}  // namespace

void RecordFailure(SummaryRow& row, std::exception_ptr e) {
  try {
    std::rethrow_exception(std::move(e));
  } catch (const InvalidInput& error) {
    Fail(row, kInvalidInput, InFlagTerms(error.what(), "batch"));
  } catch (const FileError& error) {
    Fail(row, kInvalidInput, error.what());
  } catch (const std::exception& error) {
    Fail(row, kInternalError, fmt::format("internal error: {}", error.what()));
  }
}

RecordingOutputs ComputeRecording(const BatchSettings& b, const BatchRecording& r,
                                  const fs::path& folder, const std::optional<std::string>& sha256,
                                  const RecordingData* data) {
  RecordingOutputs o;
  SummaryRow& row = o.row;
  row["id"] = r.id;
  row["file"] = r.file;
  if (sha256) {
    row["sha256"] = *sha256;
  } else if (data == nullptr) {
    try {
      row["sha256"] = Sha256Hex(workflow::ReadFile(r.file));
    } catch (const FileError&) {
      RecordFailure(row, std::current_exception());
      o.failed = true;
      return o;
    }
  }
  const auto fail = [&](int code, const std::string& message) {
    Fail(row, code, message);
    o.failed = true;
    return o;
  };
  try {
    const std::string models = (folder / kModelsFile).string();
    const workflow::FitFilesResult fitted =
        data ? workflow::FitRecorded({data->data}, {}, {data->name}, r.options.fit, r.comparison)
             : workflow::FitFiles({r.file}, {}, r.options.fit, r.comparison);
    o.models_json = workflow::FormatModelsFile(workflow::ModelsContent(fitted));
    AddFit(row, fitted);
    const ident::Comparison& comparison = fitted.step.comparison;
    const ident::ModelAssessment& selected = comparison.models[comparison.selected_index];
    if (!selected.fit.IsSolutionUsable()) {
      return fail(kNumericalFailure,
                  fmt::format("no candidate produced a usable model ({})", selected.fit.message));
    }
    if (b.tune) {
      // What `tune --model FOLDER/models.json` computes, from the fit in memory: the
      // recording's Ts (as models.json records it, in round-trip form) and the models as
      // models.json holds them (PlantsOf), named as the file, with no --order asked for
      // (gains.json then calls the recommended model "nominal"). The resolution comes
      // first, as in TuneModelFile, so that an invalid setting is reported as tune does.
      const design::TuningOptions tuning =
          workflow::ResolveTuning(r.options.tuning, fitted.data.front().Ts());
      const workflow::PlantSet plants =
          workflow::PlantsOf(comparison, comparison.selected_index, models);
      const workflow::TuneStep tuned = workflow::Tune(plants, tuning, r.options.tuning);
      if (!tuned.result.IsSolutionUsable()) {
        return fail(kNumericalFailure, InFlagTerms(tuned.result.message, "batch"));
      }
      o.gains_json = workflow::FormatGainsFile(tuned);
      AddTuning(row, tuned);
      if (b.exported) {
        // `export FOLDER/gains.json`, from the tuning in memory.
        const workflow::ExportStep exported = workflow::Export(
            workflow::GainsDocumentOf(tuned, (folder / kGainsFile).string()), r.options.exported);
        o.header = workflow::FormatExportHeader(exported);
        o.header_json = workflow::FormatExportJson(exported);
      }
    }
  } catch (...) {
    RecordFailure(row, std::current_exception());
    o.failed = true;
    return o;
  }
  row["status"] = "ok";
  row["exit_code"] = kSuccess;
  row["error"] = "";
  return o;
}

}  // namespace identune::cli
