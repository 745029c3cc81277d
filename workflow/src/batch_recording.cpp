// One recording of `identune batch` (batch_recording.h): its options, the plan of a
// source, its computation in memory and its summary row.
#include "identune/workflow/batch_recording.h"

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

#include "identune/analysis/error.h"
#include "identune/ident/process_fit.h"
#include "identune/workflow/analyze.h"
#include "identune/workflow/choices.h"
#include "identune/workflow/csv_writer.h"
#include "identune/workflow/exit_codes.h"
#include "identune/workflow/export.h"
#include "identune/workflow/export_file.h"
#include "identune/workflow/fit.h"
#include "identune/workflow/flag_names.h"
#include "identune/workflow/gains_file.h"
#include "identune/workflow/gains_json.h"
#include "identune/workflow/json_util.h"
#include "identune/workflow/manifest_file.h"
#include "identune/workflow/models_file.h"
#include "identune/workflow/read_file.h"
#include "identune/workflow/setting_error.h"
#include "identune/workflow/sha256.h"
#include "identune/workflow/text_format.h"
#include "identune/workflow/tune.h"

namespace identune::workflow {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The fit's options as batch checks them, refused in batch's terms: a setting by its flag
// ("--robust-loss: ..."), the library's rule as a usage error of batch ("batch: ...").
ident::ComparisonOptions BatchComparisonOptions(const FitSettings& fit) {
  try {
    return ComparisonOptionsOf(fit, false);
  } catch (const SettingError& e) {
    throw InvalidInput(FlagOf(e.field()) + ": " + e.rule());
  } catch (const InvalidInput& e) {
    throw InvalidInput("batch: " + InFlagTerms(e.what(), "batch"));
  }
}

// The tuning settings that act only together, refused in batch's terms ("--tf: needs a
// measurement filter (--filter 1 or 2)").
void CheckCombination(const TuningSettings& tuning) {
  try {
    CheckTuningCombination(tuning);
  } catch (const SettingError& e) {
    throw InvalidInput(FlagOf(e.field()) + ": " + InFlagTerms(e.rule(), "batch"));
  }
}

}  // namespace

BatchSettings BatchSettingsOf(const std::vector<std::string>& arguments) {
  BatchSettings b;
  for (const RecordingSetting& s : RecordingSettings()) b.steps.emplace(s.name, s.step);
  for (const std::string& argument : arguments) {
    if (argument == "--tune" || argument == "--export") {
      (argument == "--tune" ? b.tune : b.exported) = true;
      continue;
    }
    const std::size_t equals = argument.find('=');
    const bool flag = argument.rfind("--", 0) == 0;
    const std::string name = !flag                         ? std::string()
                             : equals == std::string::npos ? argument.substr(2)
                                                           : argument.substr(2, equals - 2);
    const RecordingSetting* setting = FindRecordingSetting(name);
    if (setting == nullptr) {
      throw InvalidInput(fmt::format("batch: {}: not an option of a recording", argument));
    }
    if (equals == std::string::npos) {
      throw InvalidInput(fmt::format("batch: --{}: needs a value (--{}=VALUE)", name, name));
    }
    const std::string text = argument.substr(equals + 1);
    const std::string why = setting->set(b.recording, text);
    if (!why.empty()) throw InvalidInput(fmt::format("--{}: {}", name, why));
    b.given[name] = text;
  }
  if (b.exported && !b.tune) throw InvalidInput("--export requires --tune");
  CheckBatchSettings(b);
  return b;
}

void CheckBatchSettings(const BatchSettings& b) {
  // Checked before any recording starts (a row's overrides are checked with it).
  (void)BatchComparisonOptions(b.recording.fit);
  CheckCombination(b.recording.tuning);
}

bool Runs(const BatchSettings& b, Step step) {
  return step == Step::kFit || (step == Step::kTune && b.tune) ||
         (step == Step::kExport && b.exported);
}

BatchRecording Prepare(const BatchSettings& b, const ManifestRow& row, const std::string& manifest,
                       const fs::path& base) {
  BatchRecording r;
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
  // Each cell read as its flag reads it (workflow/recording_settings.h).
  for (const ManifestCell& cell : row.options) {
    const std::string why = FindRecordingSetting(cell.column)->set(r.options, cell.value);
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
    r.comparison = BatchComparisonOptions(r.options.fit);
    CheckCombination(r.options.tuning);
  } catch (const InvalidInput& e) {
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
    for (const ManifestRow& row : FolderRows(source)) {
      plan.recordings.push_back(Prepare(b, row, source.string(), source));
    }
    return plan;
  }
  std::vector<std::string> columns;
  for (const auto& [name, step] : b.steps) columns.push_back(name);
  const std::vector<ManifestRow> rows = ParseManifest(ReadFile(source), source_text, columns);
  std::vector<std::string> unused;
  for (const ManifestRow& row : rows) {
    plan.recordings.push_back(Prepare(b, row, source_text, source.parent_path()));
    for (const ManifestCell& cell : row.options) {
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
    for (const char* c : {"Kp", "Ti", "Td", "b", "N", "controller_Ts_s", "ise", "Ms", "objective",
                          "objective_value", "filter_order", "Tf", "Mt", "Mks"}) {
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
  return FormatJson(value);
}

}  // namespace

std::string SummaryCsvLine(const SummaryRow& row, const std::vector<std::string>& columns) {
  std::string line;
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (c > 0) line += ',';
    line += CsvValue(ValueAt(row, columns[c]));
  }
  return line;
}

std::string SummaryJsonLine(const SummaryRow& row, const std::vector<std::string>& columns) {
  std::string line = "{";
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const json value = ValueAt(row, columns[c]);
    line += fmt::format("{}{}:{}", c ? "," : "", json(columns[c]).dump(),
                        value.is_null() && columns[c] == "warnings" ? "[]" : FormatJson(value));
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
  for (const ReportedParameter& p : ReportedParameters(m)) {
    row[p.name] = FiniteOrNull(p.value);
    row[p.name + "_sd"] = FiniteOrNull(p.stddev);
  }
  json& warnings = row["warnings"];
  for (const std::string& w : fitted.step.data_warnings.front()) warnings.push_back(w);
  for (const std::string& w : c.warnings) warnings.push_back(InFlagTerms(w, "batch"));
}

void AddTuning(SummaryRow& row, const TuneStep& step) {
  const design::PidGains& g = *step.result.gains;
  row["Kp"] = g.Kp();
  row["Ti"] = g.Ti();
  row["Td"] = g.Td();
  row["b"] = g.b();
  row["N"] = g.N();
  row["controller_Ts_s"] = step.tuning.closed_loop.Ts;
  row["ise"] = FiniteOrNull(SetpointIse(step));
  row["Ms"] = FiniteOrNull(step.result.Ms);
  row["objective"] = ObjectiveName(step.tuning.objective);
  row["objective_value"] = FiniteOrNull(step.result.objective);
  row["filter_order"] = g.filter().order;
  row["Tf"] = g.filter().order == 0 ? json(nullptr) : json(g.filter().Tf);
  row["Mt"] = FiniteOrNull(step.result.Mt);
  row["Mks"] = FiniteOrNull(step.result.Mks);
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
      row["sha256"] = Sha256Hex(ReadFile(r.file));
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
    const FitFilesResult fitted =
        data ? FitRecorded({data->data}, {}, {data->name}, r.options.fit, r.comparison)
             : FitFiles({r.file}, {}, r.options.fit, r.comparison);
    o.models_json = FormatModelsFile(ModelsContent(fitted));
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
          ResolveTuning(r.options.tuning, fitted.data.front().Ts());
      const PlantSet plants = PlantsOf(comparison, comparison.selected_index, models);
      const TuneStep tuned = Tune(plants, tuning, r.options.tuning);
      if (!tuned.result.IsSolutionUsable()) {
        return fail(kNumericalFailure, InFlagTerms(tuned.result.message, "batch"));
      }
      o.gains_json = FormatGainsFile(tuned);
      AddTuning(row, tuned);
      if (b.exported) {
        // `export FOLDER/gains.json`, from the tuning in memory.
        const ExportStep exported =
            Export(GainsDocumentOf(tuned, (folder / kGainsFile).string()), r.options.exported);
        o.header = FormatExportHeader(exported);
        o.header_json = FormatExportJson(exported);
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

}  // namespace identune::workflow
