// The steps of the main job (fit, tune, analyze, export, report) as functions that return
// their files' text and their terminal summary instead of printing and writing, so that
// each subcommand and `identune run` share one implementation.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "identune/design/pid_tuner.h"
#include "identune/ident/io_data.h"
#include "identune/ident/model_comparison.h"

namespace identune::cli {

struct FitStep {
  ident::Comparison comparison;
  std::string models_json;         ///< models.json
  std::string table;               ///< the comparison as printed by `fit`
  std::vector<std::string> notes;  ///< e.g. why no empirical frequency response
};
/// Fits and compares; the models.json records the first recording's series for the report
/// and the empirical frequency response of all recordings (Welch segments of
/// `frf_segment_samples`, 0: the resolution rule with the recommended model's response
/// length, ident/spectral_analysis.h).
FitStep FitRecordings(const std::vector<ident::IoData>& data,
                      const std::vector<ident::IoData>& validation,
                      const std::vector<std::string>& files,
                      const ident::ComparisonOptions& options, int frf_segment_samples = 0);

struct TuneOptions {
  std::string model;
  std::string model_name;  ///< how gains.json names the model file (default: `model`)
  std::optional<int> order;
  design::TuningOptions tuning;
  std::string reference = "step";
  std::string ms_loop = "continuous";
  std::string robust_objective = "max";
  bool robust = false;
  int robust_samples = 0;
  bool no_polish = false;
  bool compare_paper = false;
  std::string out;
  bool force = false;  ///< --force: out may replace an existing file
  bool json = false;
  bool Ts_given = false;
  bool progress = true;  ///< draw the progress bar (on a terminal)
};
struct TuneStep {
  bool feasible = false;
  std::string message;     ///< when infeasible
  std::string gains_json;  ///< gains.json
  std::string table;       ///< the gains, warnings and baselines as printed by `tune`
  double Ts = 0.0;         ///< the sample time tuned for
};
TuneStep Tune(TuneOptions options);

struct AnalyzeOptions {
  std::string model;
  std::optional<int> order;
  std::string pid;
  double Ts = 0.001;
  double horizon_s = 2.0;
  std::string reference;
  double noise_sd = 0.0;
  std::uint64_t seed = 1;
  double load_disturbance = 0.0;
  double load_disturbance_time_s = 0.0;
  std::string out;
  bool force = false;  ///< --force: out may replace an existing file
  bool json = false;
  bool sampled = false;  ///< --Ts given: analyse the sampled loop too
};
struct AnalyzeStep {
  std::string analysis_json;
  std::string table;
};
AnalyzeStep Analyze(const AnalyzeOptions& options);

struct ExportOptions {
  std::string gains;
  std::optional<double> Ts;
  std::string format = "c";
  std::string type = "float";
  std::string prefix = "identune";
  std::optional<double> umin, umax, Tt;
  std::string out;
  bool force = false;  ///< --force: out may replace an existing file
};
struct ExportStep {
  std::string text;  ///< the header or the JSON
  std::string note;  ///< e.g. "--Ts differs from the gains file's"
  double Ts = 0.0;
};
ExportStep Export(const ExportOptions& options);

}  // namespace identune::cli
