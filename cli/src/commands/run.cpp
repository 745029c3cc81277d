// identune run: the main job, from a recording to firmware gains and a report in one
// command. Steps: fit orders 1-3 -> take the recommended order -> tune -> analyze (the
// continuous and the sampled loop) -> export (C header and JSON) -> report. Without DATA
// it runs on the recording shipped in datasets/paper-servo, compiled into the executable.
// Writes into DIR: models.json, gains.json, analysis.json, pid_gains.h, pid_gains.json,
// report.html and run.json (command line, version, input SHA-256s, each step's time).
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
#include "json_util.h"
#include "report.h"
#include "sha256.h"
#include "steps.h"
#include "text_format.h"

namespace identune::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct RunOptions {
  std::vector<std::string> files;  // empty: the embedded default recording
  std::string out = "identune-out";
  bool force = false;
  ident::CsvOptions columns;
  std::vector<int> orders = {1, 2, 3};
  double validation_fraction = 0.3;
  std::optional<double> max_delay_s;
  int frf_segment_samples = 0;
  TuneOptions tune;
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

int RunMainJob(RunOptions o) {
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
    data.push_back(ident::ParseCsv(text, kDefaultDatasetName, o.columns));
    inputs.push_back({{"file", std::string(kDefaultDatasetName) + " (built in)"},
                      {"sha256", Sha256Hex(text)},
                      {"bytes", text.size()}});
  } else {
    for (const std::string& file : o.files) {
      const std::string text = ReadFile(file);
      names.push_back(file);
      data.push_back(ident::ParseCsv(text, file, o.columns));
      inputs.push_back({{"file", fs::absolute(file).string()},
                        {"sha256", Sha256Hex(text)},
                        {"bytes", text.size()}});
    }
  }
  for (std::size_t i = 0; i < data.size(); ++i) {
    for (const std::string& w : ident::Summarize(data[i]).warnings) {
      fmt::print("warning: {}: {}\n", names[i], w);
    }
  }
  clock.Done("read");

  fmt::print("fit: orders");
  for (const int k : o.orders) fmt::print(" {}", k);
  fmt::print(" on {} ({} samples at Ts {} s)\n", fmt::join(names, ", "), data.front().size(),
             FormatNumber(data.front().Ts()));
  ident::ComparisonOptions comparison;
  comparison.orders = o.orders;
  comparison.validation_fraction = o.validation_fraction;
  comparison.fit.max_delay_s = o.max_delay_s;
  ThrowIfInvalid(comparison);
  const FitStep fit = FitRecordings(data, {}, names, comparison, o.frf_segment_samples);
  clock.Done("fit");
  for (const std::string& note : fit.notes) fmt::print("note: {}\n", note);
  const ident::ModelAssessment& selected = fit.comparison.models[fit.comparison.selected_index];
  if (selected.fit.termination != ident::FitTermination::kConvergence) {
    fmt::print(stderr, "identune: no model order converged ({})\n", selected.fit.message);
    return kNumericalFailure;
  }
  fs::create_directories(dir);
  const fs::path models = dir / "models.json", gains = dir / "gains.json",
                 analysis = dir / "analysis.json", header = dir / "pid_gains.h",
                 header_json = dir / "pid_gains.json", report = dir / "report.html",
                 run = dir / "run.json";
  WriteFileAtomically(models, fit.models_json);

  const int order = selected.order;
  fmt::print("model: order {} recommended ({})\n", order, fit.comparison.reason);
  TuneOptions& t = o.tune;
  t.model = models.string();
  t.model_name = "models.json";  // beside gains.json, wherever the folder goes
  t.order = order;
  fmt::print("tune: GA {} x {}, Ms <= {}\n", t.tuning.ga.population, t.tuning.ga.generations,
             FormatNumber(t.tuning.ms_limit));
  const TuneStep tuned = Tune(t);
  clock.Done("tune");
  if (!tuned.feasible) {
    fmt::print(stderr, "identune: {}\n", tuned.message);
    return kNumericalFailure;
  }
  WriteFileAtomically(gains, tuned.gains_json);

  AnalyzeOptions a;
  a.model = models.string();
  a.order = order;
  a.pid = gains.string();
  a.Ts = tuned.Ts;
  a.horizon_s = t.tuning.horizon_s;
  a.sampled = true;
  const AnalyzeStep analysed = Analyze(a);
  WriteFileAtomically(analysis, analysed.analysis_json);
  clock.Done("analyze");

  ExportOptions e;
  e.gains = gains.string();
  e.format = "c";
  WriteFileAtomically(header, Export(e).text);
  e.format = "json";
  WriteFileAtomically(header_json, Export(e).text);
  clock.Done("export");

  json record = {{"identune", IDENTUNE_VERSION},
                 {"command_line", CommandLine()},
                 {"inputs", inputs},
                 {"output_folder", fs::absolute(dir).string()},
                 {"files",
                  {"models.json", "gains.json", "analysis.json", "pid_gains.h", "pid_gains.json",
                   "report.html", "run.json"}},
                 {"steps", steps}};
  WriteFileAtomically(report, BuildReport({fit.models_json, tuned.gains_json,
                                           analysed.analysis_json, FormatJson(record, 1)}));
  clock.Done("report");
  record["steps"] = steps;
  WriteFileAtomically(run, FormatJson(record, 1) + "\n");

  // The summary.
  const json g = json::parse(tuned.gains_json), an = json::parse(analysed.analysis_json);
  auto number = [](const json& v) {
    return v.is_number() ? FormatNumber(v.get<double>()) : std::string("none");
  };
  fmt::print("\nselected model: order {}, G(s) = {}, fit {} % (validation)\n", order,
             FormatTransferFunction(selected.fit.model->ToTransferFunction()),
             selected.fit_validation_percent ? FormatNumber(*selected.fit_validation_percent)
                                             : std::string("n/a"));
  fmt::print("gains: Kp {}, Ti {} s, Td {} s, b {}, N {} (Ts {} s)\n", number(g["Kp"]),
             number(g["Ti"]), number(g["Td"]), number(g["b"]), number(g["N"]),
             FormatNumber(tuned.Ts));
  const json& loop = an["loop"];
  fmt::print("ISE {}, Ms {} (limit {}), gain margin {}, phase margin {} deg, delay margin {} s\n",
             number(g["objective"]["ise"]), number(loop["Ms"]), FormatNumber(t.tuning.ms_limit),
             number(loop["gain_margin"]), number(loop["phase_margin_deg"]),
             number(loop["delay_margin_s"]));
  for (const auto& w : g["warnings"]) fmt::print("warning: {}\n", w.get<std::string>());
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
      "run",
      "The main job: fit, tune, analyze, export and report (default data: the shipped "
      "paper-servo recording)");
  c->add_option("DATA", o->files, "Recordings (CSV); omit for the shipped default");
  c->add_option("--out", o->out, "Output folder")->capture_default_str();
  c->add_flag("--force", o->force, "Replace the files of an existing output folder");
  AddColumnOptions(*c, o->columns, "--data-Ts");
  c->add_option("--orders", o->orders, "Orders to fit, e.g. 1,2,3")
      ->delimiter(',')
      ->capture_default_str();
  c->add_option("--validation-fraction", o->validation_fraction, "Share of each record held out")
      ->check(CLI::Range(0.0, 0.9))
      ->capture_default_str();
  c->add_option("--max-delay-s", o->max_delay_s, "Largest deadtime scanned [s]")
      ->check(kNonNegative);
  AddFrfOption(*c, o->frf_segment_samples);
  auto& t = o->tune;
  c->add_option("--ms", t.tuning.ms_limit, "Largest allowed Ms")
      ->check(CLI::Range(1.0001, 100.0))
      ->capture_default_str();
  c->add_option("--Ts", t.tuning.Ts, "Controller sample time [s] (default: the recording's)")
      ->check(kPositive);
  c->add_option("--seed", t.tuning.ga.seed, "GA seed")->capture_default_str();
  c->add_option("--population", t.tuning.ga.population, "GA population")
      ->check(CLI::Range(2, 100000));
  c->add_option("--generations", t.tuning.ga.generations, "GA generations")
      ->check(CLI::Range(0, 100000));
  c->add_option("--horizon-s", t.tuning.horizon_s, "Simulated time of the objective [s]")
      ->check(kPositive)
      ->capture_default_str();
  c->add_option("--N", t.tuning.N, "Derivative filter constant")->check(kPositive);
  c->add_option("--b-max", t.tuning.b_max, "Upper bound of b")->check(kPositive);
  c->add_option("--kp-max", t.tuning.kp_max, "Upper bound of Kp")->check(kPositive);
  c->add_option("--ti-max", t.tuning.ti_max, "Upper bound of Ti [s]")->check(kPositive);
  c->add_option("--td-max", t.tuning.td_max, "Upper bound of Td [s]")->check(kPositive);
  c->add_option("--ms-loop", t.ms_loop, "Loop whose Ms is constrained")
      ->check(CLI::IsMember({"continuous", "sampled"}));
  c->add_flag("--robust", t.robust, "Tune for every fitted order at once");
  c->add_option("--threads", t.tuning.ga.threads, "Worker threads (0: all cores)")
      ->check(CLI::Range(0, 1024));
  c->add_flag("--compare-paper", t.compare_paper, "Add the paper's Table 3 to the baselines");
  c->callback([&action, o, c] {
    o->tune.Ts_given = c->count("--Ts") > 0;
    std::sort(o->orders.begin(), o->orders.end());
    action = [o] { return RunMainJob(*o); };
  });
}

std::string& CommandLine() {
  static std::string line;
  return line;
}

}  // namespace identune::cli
