// models.json, written by `identune fit` and read by every command taking --model:
//   {"identune": VERSION, "data": {...}, "models": [{"order": 2, "structure": "P2D",
//    "input", "num", "den", "delay_s", "parameters", "stddev", "covariance", "fit_percent",
//    "mse", "aic", "aicc", "bic", "fpe", "residuals", "solver"}, ...], "selected_order": 2,
//    "selected_structure": "P2D", "selected_model": 1, "selected_key": "2",
//    "frequency_response": {...}}
// "order" is the number in the structure's code (P1DI has order 1); num/den are the whole
// linear part (an integrator included); "input" is the input offset and dead zone in front
// of it (model_file.h), null for a linear model; "selected_model" indexes "models".
// "covariance": {"parameters": ["b0", "a1", "a0", "delay_s"], "matrix": [[...], ...]}, the
// fitted parameters' covariance in that order. Absent quantities (no validation data, no
// covariance, no model: num, den and delay_s of a failed fit) are JSON null.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "identune/ident/io_data.h"
#include "identune/ident/model_comparison.h"
#include "identune/ident/spectral_analysis.h"
#include "identune/workflow/analyze.h"
#include "identune/workflow/export.h"
#include "identune/workflow/fit.h"
#include "identune/workflow/model_file.h"
#include "identune/workflow/tune.h"

namespace identune::workflow {

struct ModelsFileContent {
  std::vector<std::string> files;
  std::size_t samples = 0;
  double Ts = 0.0;
  const ident::Comparison* comparison = nullptr;
  const ident::EmpiricalFrequencyResponse* empirical =
      nullptr;  ///< absent: no "frequency_response"
  /// With `empirical`: each model's agreement with it, in the order of comparison->models.
  const std::vector<ident::EstimateAgreement>* agreement = nullptr;
  /// The first recording: its series, and every order's simulated output on it, go into
  /// "recording" for the report (every `stride`-th sample, at most 4000 points).
  const ident::IoData* first_recording = nullptr;
  /// The estimation recordings (their settled holds give the static characteristic's
  /// points when the recommended model has a dead zone); may be null.
  const std::vector<ident::IoData>* recordings = nullptr;
  /// What the empirical estimate was made from (FitStep::empirical_input).
  std::string empirical_input = "u";
};

/// What `fit` writes for `step` on `data` (the estimation recordings, named by `files`).
/// The result points into its arguments.
ModelsFileContent ModelsContent(const FitStep& step, const std::vector<ident::IoData>& data,
                                const std::vector<std::string>& files);

/// The same for the fit of files (or recordings) as fit and batch make it.
ModelsFileContent ModelsContent(const FitFilesResult& fitted);

/// The JSON text (pretty-printed, ending in a newline); never contains NaN or Inf.
std::string FormatModelsFile(const ModelsFileContent& content);

/// How the output names a model: its code, "P1D + dead zone" behind one.
std::string ModelName(const ident::ModelAssessment& m);

/// The key of a model in models.json's per-model series ("recording"'s "simulated" and
/// "residuals", "frequency_response"'s "models" and "agreement"): the order ("2") for the
/// linear all-pole structures, as before structures existed, else the code ("P1DI", with
/// "+DZ" behind a dead zone). The top-level "selected_key" names the recommended one.
std::string ModelKey(const ident::ModelAssessment& m);

/// A reported parameter of a model: its value and standard deviation (absent: not computed).
struct ReportedParameter {
  std::string name;
  double value = 0.0;
  std::optional<double> stddev;
};
/// What models.json's "parameters"/"stddev" and batch's summary list for a model: the
/// fitted parameters (ident/process_fit.h), then the first recording's output_offset and
/// initial_input_level.
std::vector<ReportedParameter> ReportedParameters(const ident::ModelAssessment& m);

/// A model of the comparison as its models.json entry reads back (ReadModelSet): the same
/// doubles, since every number is written in round-trip form, and only finite ones.
/// @throws InvalidInput for a fit without a model (the file leaves it out).
ModelEntry EntryOf(const ident::ModelAssessment& m);

}  // namespace identune::workflow
