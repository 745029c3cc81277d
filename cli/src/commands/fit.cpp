// identune fit: which model is my drive? Fits process models with deadtime to one or more
// recordings, compares them and recommends one (ident/model_comparison.h).
#include "identune/workflow/fit.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <memory>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "atomic_file.h"
#include "commands.h"
#include "exit_codes.h"
#include "identune/analysis/discretization.h"
#include "identune/analysis/error.h"
#include "identune/analysis/frequency_response.h"
#include "identune/ident/data_summary.h"
#include "identune/ident/model_comparison.h"
#include "identune/ident/recording_reader.h"
#include "identune/ident/spectral_analysis.h"
#include "identune/workflow/analyze.h"
#include "identune/workflow/export.h"
#include "identune/workflow/models_file.h"
#include "identune/workflow/text_format.h"
#include "identune/workflow/tune.h"
#include "render/comparison_printer.h"

namespace identune::cli {

namespace {

struct FitCommandOptions {
  std::vector<std::string> files;
  std::vector<std::string> validate;
  workflow::FitSettings settings;
  std::string out;
  bool force = false;
  bool json = false;
};

int RunFit(const FitCommandOptions& options, const ident::ComparisonOptions& comparison_options) {
  RefuseToReplace(options.out, options.force);
  const workflow::FitFilesResult fitted =
      workflow::FitFiles(options.files, options.validate, options.settings, comparison_options);
  const workflow::FitStep& step = fitted.step;
  const std::vector<ident::IoData>& data = fitted.data;
  const std::string models_json = workflow::FormatModelsFile(workflow::ModelsContent(fitted));
  if (!options.out.empty()) WriteFileAtomically(options.out, models_json);
  if (options.json) {
    fmt::print("{}", models_json);
  } else {
    for (std::size_t i = 0; i < data.size(); ++i) {
      for (const std::string& w : step.data_warnings[i]) {
        fmt::print("warning: {}: {}\n", options.files[i], w);
      }
    }
    fmt::print("{}", FormatComparison(step.comparison, data));
    if (step.empirical) {
      fmt::print("{}", FormatAgreement(step.comparison, *step.empirical, step.agreement));
    }
    for (const std::string& note : step.notes) fmt::print("note: {}\n", note);
    if (!options.out.empty()) fmt::print("wrote {}\n", options.out);
  }
  const ident::ModelAssessment& selected = step.comparison.models[step.comparison.selected_index];
  if (!selected.fit.IsSolutionUsable()) {
    fmt::print(stderr, "identune: no candidate produced a usable model ({})\n",
               selected.fit.message);
    return kNumericalFailure;
  }
  return kSuccess;
}

}  // namespace

void AddFitCommand(CLI::App& app, Action& action) {
  auto options = std::make_shared<FitCommandOptions>();
  CLI::App* command =
      app.add_subcommand("fit", "Fit process models with deadtime to recordings and recommend one");
  command->footer(workflow::Wrap(
      std::string(kCandidatesHelp) +
      "\n\n"
      "Fit % = 100 (1 - |y - yhat| / |y - mean(y)|) of the pure simulation (MATLAB compare).\n"
      "With N samples, p free parameters and V = SSR/N: AIC = N ln V + 2p + N (ln 2pi + 1),\n"
      "AICc = AIC + 2p(p+1)/(N-p-1), BIC = N ln V + p ln N + N (ln 2pi + 1), FPE = V "
      "(1+p/N)/(1-p/N).\n\n" +
      std::string(ident::kSelectionRule) +
      "\n\n"
      "Examples:\n"
      "  identune fit datasets/paper-servo/data.csv --out models.json\n"
      "  identune fit motor.csv --structures P1D,P2D --deadzone none --max-delay-s 0.1\n"
      "  identune fit run.mat --input log:2 --output log:3 --Ts 0.01"));
  command
      ->add_option("DATA", options->files,
                   "Recordings (CSV, or MATLAB .mat); several share one model")
      ->required();
  auto* fraction = AddFitOptions(*command, options->settings);
  BeginGroup(*command, kInputGroup);
  command
      ->add_option("--validate", options->validate,
                   "Validation recording(s) instead of a held-out tail")
      ->excludes(fraction);
  AddOutputOptions(*command, options->out, options->force, "Write models.json here");
  command->add_flag("--json", options->json, "Print models.json instead of the table");
  command->callback([&action, options] {
    const ident::ComparisonOptions comparison =
        ComparisonOptionsOf(options->settings, !options->validate.empty(), "fit");
    action = [options, comparison] { return RunFit(*options, comparison); };
  });
}

}  // namespace identune::cli
