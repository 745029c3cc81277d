// identune run: the main job, from a recording to firmware gains and a report in one
// command. Steps: fit the structures -> take the recommended one -> tune -> analyze (the
// continuous and the sampled loop) -> export (C header and JSON) -> report. Without DATA
// it runs on the recording shipped in datasets/paper-servo, compiled into the executable.
// Writes into DIR: models.json, gains.json, analysis.json, pid_gains.h, pid_gains.json,
// report.html and run.json (command line, version, input SHA-256s, each step's time).
// Each step's typed result goes to the next in memory, and each file is written once from
// the result it records: nothing written is read back.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "atomic_file.h"
#include "commands.h"
#include "default_dataset.h"
#include "exit_codes.h"
#include "identune/analysis/error.h"
#include "identune/ident/csv_reader.h"
#include "identune/ident/data_summary.h"
#include "identune/ident/recording_reader.h"
#include "identune/workflow/analysis_file.h"
#include "identune/workflow/analyze.h"
#include "identune/workflow/export.h"
#include "identune/workflow/export_file.h"
#include "identune/workflow/fit.h"
#include "identune/workflow/flag_names.h"
#include "identune/workflow/gains_json.h"
#include "identune/workflow/json_util.h"
#include "identune/workflow/models_file.h"
#include "identune/workflow/read_file.h"
#include "identune/workflow/report.h"
#include "identune/workflow/sha256.h"
#include "identune/workflow/text_format.h"
#include "identune/workflow/tune.h"
#include "progress_bar.h"
#include "render/tuning_printer.h"

namespace identune::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct RunOptions {
  std::vector<std::string> files;  // empty: the embedded default recording
  std::string out = "identune-out";
  bool force = false;
  workflow::FitSettings fit;  // as `fit` takes them (the recording's sample time is --data-Ts)
  ident::ComparisonOptions comparison;  // resolved from `fit` when parsed
  workflow::TuningSettings tuning;
};

class StepClock {
 public:
  explicit StepClock(json& steps) : steps_(steps) {}
  void Done(const std::string& name) {
    const auto now = std::chrono::steady_clock::now();
    steps_.push_back(
        {{"step", name}, {"seconds", std::chrono::duration<double>(now - last_).count()}});
    last_ = now;
  }

 private:
  json& steps_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

int RunMainJob(const RunOptions& o) {
  const fs::path dir = o.out;
  if (fs::exists(dir) && !o.force) {
    throw InvalidInput(fmt::format(
        "{}: the output folder exists; give --force to replace the files of a previous run, "
        "or --out another folder",
        dir.string()));
  }
  json steps = json::array();
  StepClock clock(steps);
  // Inputs: read once, hashed as read, parsed from the same bytes.
  std::vector<ident::IoData> data;
  std::vector<std::string> names;
  json inputs = json::array();
  if (o.files.empty()) {
    const std::string_view text = DefaultDatasetCsv();
    names.emplace_back(kDefaultDatasetName);
    data.push_back(ident::ParseCsv(text, kDefaultDatasetName, o.fit.columns));
    inputs.push_back({{"file", std::string(kDefaultDatasetName) + " (built in)"},
                      {"sha256", workflow::Sha256Hex(text)},
                      {"bytes", text.size()}});
  } else {
    for (const std::string& file : o.files) {
      const std::string text = workflow::ReadFile(file);
      names.push_back(file);
      data.push_back(ident::ParseRecording(text, file, o.fit.columns));
      inputs.push_back({{"file", fs::absolute(file).string()},
                        {"sha256", workflow::Sha256Hex(text)},
                        {"bytes", text.size()}});
    }
  }
  for (std::size_t i = 0; i < data.size(); ++i) {
    for (const std::string& w : ident::Summarize(data[i]).warnings) {
      fmt::print("warning: {}: {}\n", names[i], w);
    }
  }
  clock.Done("read");

  const workflow::FitStep fit =
      workflow::FitRecordings(data, {}, names, o.comparison, o.fit.structures, o.fit.frf_segment);
  clock.Done("fit");
  std::vector<std::string> fitted;
  for (const ident::ModelAssessment& m : fit.comparison.models) {
    fitted.push_back(workflow::ModelName(m));
  }
  fmt::print("fit: {} on {} ({} samples at Ts {} s)\n", fmt::join(fitted, ", "),
             fmt::join(names, ", "), data.front().size(),
             workflow::FormatNumber(data.front().Ts()));
  for (const std::string& note : fit.notes) fmt::print("note: {}\n", note);
  const ident::ModelAssessment& selected = fit.comparison.models[fit.comparison.selected_index];
  if (!selected.fit.IsSolutionUsable()) {
    fmt::print(stderr, "identune: no candidate produced a usable model ({})\n",
               selected.fit.message);
    return kNumericalFailure;
  }
  fs::create_directories(dir);
  const fs::path models = dir / "models.json", gains = dir / "gains.json",
                 analysis = dir / "analysis.json", header = dir / "pid_gains.h",
                 header_json = dir / "pid_gains.json", report = dir / "report.html",
                 run = dir / "run.json";
  const std::string models_json =
      workflow::FormatModelsFile(workflow::ModelsContent(fit, data, names));
  WriteFileAtomically(models, models_json);

  fmt::print("model: {} recommended ({})\n", workflow::ModelName(selected), fit.comparison.reason);
  const workflow::TuningSettings& settings = o.tuning;
  fmt::print("tune: GA {} x {}, Ms <= {}\n", settings.tuning.ga.population,
             settings.tuning.ga.generations, workflow::FormatNumber(settings.tuning.ms_limit));
  // A controller runs at the rate the plant was recorded at, unless told otherwise; the
  // models as models.json holds them, named as it lies beside gains.json.
  const design::TuningOptions tuning = workflow::ResolveTuning(settings, data.front().Ts());
  // As `tune --model models.json --order K` with the recommended order K names them.
  workflow::PlantSet plants =
      workflow::PlantsOf(fit.comparison, fit.comparison.selected_index, "models.json");
  plants.order = selected.structure.order();
  const workflow::TuneStep tuned = [&] {
    ProgressBar bar("tune", tuning.ga.generations);
    ProgressBar sweep("trade-off", settings.tradeoff_points);
    return workflow::Tune(plants, tuning, settings, TuningStatus(bar, tuning.objective),
                          TradeoffStatus(sweep, bar));
  }();
  clock.Done("tune");
  if (!tuned.result.IsSolutionUsable()) {
    fmt::print(stderr, "identune: {}\n", workflow::InFlagTerms(tuned.result.message));
    return kNumericalFailure;
  }
  const design::PidGains& pid = *tuned.result.gains;
  nlohmann::json gains_object = workflow::GainsObject(tuned);
  const std::string gains_json = workflow::FormatJson(gains_object, 1) + "\n";
  WriteFileAtomically(gains, gains_json);

  workflow::AnalyzeOptions a;
  a.Ts = tuning.closed_loop.Ts;
  a.horizon_s = tuning.closed_loop.horizon_s;
  if (settings.reference != "step") a.reference = settings.reference;
  a.sampled = true;
  const workflow::AnalyzeStep analysed = workflow::Analyze(plants.nominal, pid, a, plants.input);
  const std::string analysis_json = workflow::FormatAnalysisFile(analysed);
  WriteFileAtomically(analysis, analysis_json);
  clock.Done("analyze");

  // The export of the gains just tuned, with the analysis just made for its provenance.
  const workflow::GainsDocument document{pid, tuning.closed_loop.Ts, false, std::move(gains_object),
                                         gains.string()};
  const workflow::ExportStep exported =
      workflow::Export(document, workflow::ExportOptions{}, analysed.loop);
  WriteFileAtomically(header, workflow::FormatExportHeader(exported));
  WriteFileAtomically(header_json, workflow::FormatExportJson(exported));
  clock.Done("export");

  json record = {{"identune", IDENTUNE_VERSION},
                 {"command_line", CommandLine()},
                 {"inputs", inputs},
                 {"output_folder", fs::absolute(dir).string()},
                 {"files",
                  {"models.json", "gains.json", "analysis.json", "pid_gains.h", "pid_gains.json",
                   "report.html", "run.json"}},
                 {"steps", steps}};
  WriteFileAtomically(report, workflow::BuildReport({models_json, gains_json, analysis_json,
                                                     workflow::FormatJson(record, 1)}));
  clock.Done("report");
  record["steps"] = steps;
  WriteFileAtomically(run, workflow::FormatJson(record, 1) + "\n");

  // The summary, from the results themselves.
  const analysis::LoopAnalysis& loop = analysed.loop;
  fmt::print("\nselected model: {}, G(s) = {}, fit {} % (validation)\n",
             workflow::ModelName(selected),
             workflow::FormatTransferFunction(selected.fit.model->ToTransferFunction()),
             workflow::FormatFinite(selected.fit_validation_percent, "n/a"));
  fmt::print("gains: Kp {}, Ti {} s, Td {} s, b {}, {} (Ts {} s)\n",
             workflow::FormatFinite(pid.Kp()), workflow::FormatFinite(pid.Ti()),
             workflow::FormatFinite(pid.Td()), workflow::FormatFinite(pid.b()),
             FilterText(pid, tuning.tune_N), workflow::FormatNumber(tuning.closed_loop.Ts));
  fmt::print("{} {}, Ms {} (limit {}), gain margin {}, phase margin {} deg, delay margin {} s\n",
             workflow::ObjectiveLabel(tuning.objective),
             workflow::FormatFinite(tuned.result.objective), workflow::FormatFinite(loop.peaks.Ms),
             workflow::FormatNumber(tuning.ms_limit),
             workflow::FormatFinite(loop.margins.gain_margin),
             workflow::FormatFinite(loop.margins.phase_margin_deg),
             workflow::FormatFinite(loop.margins.delay_margin_s));
  for (const auto& w : tuned.warnings) fmt::print("warning: {}\n", workflow::InFlagTerms(w, "run"));
  fmt::print(
      "\nwrote {}/: models.json gains.json analysis.json pid_gains.h pid_gains.json run.json\n",
      dir.string());
  fmt::print("report: {}\n", fs::absolute(report).string());
  return kSuccess;
}

}  // namespace

void AddRunCommand(CLI::App& app, Action& action) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* c = app.add_subcommand(
      "run", "The main job: fit, tune, analyze, export and report, in one output folder");
  c->footer(workflow::Wrap(
      "Writes OUT/models.json, gains.json, analysis.json, pid_gains.h, run.json and "
      "report.html: what fit, tune, analyze --sampled, export and report write, byte for "
      "byte. Without DATA it runs on the shipped paper-servo recording "
      "(datasets/paper-servo/data.csv). The recording's sample time is --data-Ts here; --Ts "
      "is the controller's.\n\n" +
      std::string(kCandidatesHelp) +
      "\n\n"
      "Examples:\n"
      "  identune run\n"
      "  identune run motor.csv --out motor-out --ms 1.3\n"
      "  identune run drive.mat --input u --output speed --data-Ts 0.001 --Ts 0.001"));
  c->add_option("DATA", o->files, "Recordings (CSV, or MATLAB .mat); omit for the shipped default");
  AddFitOptions(*c, o->fit, "--data-Ts");
  AddTuningOptions(*c, o->tuning);
  BeginGroup(*c, kOutputGroup);
  c->add_option("--out", o->out, "Output folder")->capture_default_str();
  c->add_flag("--force", o->force, "Replace the files of an existing output folder");
  c->callback([&action, o, c] {
    o->tuning.Ts_given = c->count("--Ts") > 0;
    RefuseTuningCombination(o->tuning);
    o->comparison = ComparisonOptionsOf(o->fit, false, "run");
    action = [o] { return RunMainJob(*o); };
  });
}

std::string& CommandLine() {
  static std::string line;
  return line;
}

}  // namespace identune::cli
