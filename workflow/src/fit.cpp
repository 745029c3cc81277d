// identune fit: which model is my drive? Fits process models with deadtime to one or more
// recordings, compares them and recommends one (ident/model_comparison.h).
#include "identune/workflow/fit.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iterator>
#include <memory>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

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
#include "identune/workflow/read_file.h"
#include "identune/workflow/setting_error.h"
#include "identune/workflow/setting_rules.h"
#include "identune/workflow/text_format.h"
#include "identune/workflow/tune.h"

namespace identune::workflow {
namespace {

void ParseRobustLoss(const std::string& text, ident::ProcessFitOptions& fit) {
  const auto colon = text.find(':');
  const std::string name = text.substr(0, colon);
  if (name == "none" && colon == std::string::npos) return;
  if (name != "huber" && name != "cauchy") {
    throw SettingError("robust_loss", "'" + text + "' is not none, huber:SCALE or cauchy:SCALE");
  }
  fit.loss = name == "huber" ? ident::RobustLoss::kHuber : ident::RobustLoss::kCauchy;
  if (colon != std::string::npos) {
    const std::string scale = text.substr(colon + 1);
    double value = 0.0;
    const auto result = std::from_chars(scale.data(), scale.data() + scale.size(), value);
    if (result.ec != std::errc() || result.ptr != scale.data() + scale.size() || !(value > 0.0) ||
        !std::isfinite(value)) {
      throw SettingError("robust_loss", "scale '" + scale + "' is not a positive number");
    }
    fit.loss_scale = value;
  }
}

// Log-spaced bins of the empirical estimate kept in models.json.
constexpr int kEmpiricalPoints = 120;
}  // namespace

FitStep FitRecordings(const std::vector<ident::IoData>& data,
                      const std::vector<ident::IoData>& validation,
                      const std::vector<std::string>& files, ident::ComparisonOptions options,
                      const StructureSettings& structures, int frf_segment) {
  FitStep step;
  for (std::size_t i = 0; i < data.size(); ++i) {
    try {
      const ident::DataSummary summary = ident::Summarize(data[i]);
      ident::ThrowIfUnidentifiable(summary);
      step.data_warnings.push_back(summary.warnings);
    } catch (const InvalidInput& e) {
      throw InvalidInput(
          fmt::format("{}: {}", i < files.size() ? files[i] : "recording", e.what()));
    }
  }
  // The candidates come from the evidence (ident::AutoCandidates), not from the detectors,
  // which only describe the data (their warnings above).
  options.structures = ResolveStructures(structures);
  options.screen = UsesAuto(structures);
  options.deadzones = ResolveDeadZones(structures, ident::AutoCandidates(data, options).deadzones);
  try {
    step.comparison = ident::FitAndCompare(data, options, validation);
  } catch (const InvalidInput& e) {
    // The library numbers experiments from 1 in the order given: name the files.
    std::string names;
    for (std::size_t i = 0; i < files.size(); ++i) {
      names += fmt::format("{}{} = {}", i ? ", " : "", i + 1, files[i]);
    }
    throw InvalidInput(files.size() == 1 ? fmt::format("{}: {}", files.front(), e.what())
                                         : fmt::format("{} (experiments {})", e.what(), names));
  }
  const ident::Comparison& comparison = step.comparison;
  // Welch's estimate over every recording (estimation and validation parts: it is not
  // fitted to anything), with segments sized for the recommended model's response.
  std::optional<ident::EmpiricalFrequencyResponse>& empirical = step.empirical;
  const auto& selected_model = comparison.models[comparison.selected_index].fit.model;
  if (!selected_model) {
    step.notes.push_back("no empirical frequency response: no model to size its segments");
  } else {
    ident::SpectralOptions spectral;
    spectral.segment_samples = frf_segment;
    spectral.points = kEmpiricalPoints;
    spectral.response_length_s = ident::ResponseLengthS(selected_model->ToTransferFunction());
    // Behind a dead zone the linear part is driven by v = dz(u), not u: the estimate is made
    // from the recommended model's v, so that it measures what the models' curves describe
    // (from u, the zone would lower the apparent gain at every frequency).
    const analysis::InputMap& map = selected_model->input();
    std::vector<std::vector<double>> mapped;
    std::vector<ident::SpectralRecord> records;
    for (const auto* set : {&data, &validation}) {
      for (const ident::IoData& d : *set) {
        if (!map.deadzone) {
          records.push_back({d.u(), d.y()});
          continue;
        }
        std::vector<double>& v = mapped.emplace_back();
        v.reserve(d.size());
        for (const double u : d.u()) v.push_back(map(u));
      }
    }
    if (map.deadzone) {
      std::size_t i = 0;
      for (const auto* set : {&data, &validation}) {
        for (const ident::IoData& d : *set) records.push_back({mapped[i++], d.y()});
      }
      step.empirical_input =
          fmt::format("v = dz(u), the recommended model's effective input (dead zone [{}, {}])",
                      FormatNumber(map.deadzone->lower), FormatNumber(map.deadzone->upper));
      step.notes.push_back("the empirical frequency response is estimated from " +
                           step.empirical_input + " to y");
    }
    try {
      empirical = ident::EstimateFrequencyResponse(records, data.front().Ts(), spectral);
      // Each model's agreement with the estimate, once: models.json and the table show it
      // (an empty one for a fit without a model, which neither shows).
      for (const ident::ModelAssessment& m : comparison.models) {
        step.agreement.push_back(
            m.fit.model ? ident::CompareWithEstimate(
                              *empirical, analysis::SampledPlant(m.fit.model->ToTransferFunction(),
                                                                 data.front().Ts()))
                        : ident::EstimateAgreement{});
      }
      if (empirical->segment_limited) {
        step.notes.push_back(fmt::format(
            "the records are short for the plant's response ({} s): the frequency response "
            "is estimated on segments of {} samples, so features narrower than {} rad/s (a "
            "sharp resonance) appear flattened",
            FormatNumber(spectral.response_length_s), empirical->segment_samples,
            FormatNumber(empirical->resolution_rad_per_s)));
      }
    } catch (const InvalidInput& e) {
      step.notes.push_back(fmt::format("no empirical frequency response: {}", e.what()));
    }
  }
  return step;
}

FitFilesResult FitFiles(const std::vector<std::string>& files,
                        const std::vector<std::string>& validate, const FitSettings& settings,
                        const ident::ComparisonOptions& options) {
  std::vector<ident::IoData> data, validation;
  data.reserve(files.size());
  validation.reserve(validate.size());
  for (const std::string& file : files) {
    data.push_back(ident::ReadRecording(file, settings.columns));
  }
  for (const std::string& file : validate) {
    validation.push_back(ident::ReadRecording(file, settings.columns));
  }
  return FitRecorded(std::move(data), validation, files, settings, options);
}

FitFilesResult FitRecorded(std::vector<ident::IoData> data,
                           const std::vector<ident::IoData>& validation,
                           const std::vector<std::string>& names, const FitSettings& settings,
                           const ident::ComparisonOptions& options) {
  FitFilesResult result;
  result.data = std::move(data);
  result.step = FitRecordings(result.data, validation, names, options, settings.structures,
                              settings.frf_segment);
  result.names = names;
  return result;
}

std::vector<ident::DeadZoneFit> ResolveDeadZones(const StructureSettings& settings,
                                                 const std::vector<ident::DeadZoneFit>& automatic) {
  switch (settings.deadzone) {
    case DeadZoneChoice::kNone:
      return {ident::DeadZoneFit::kNone};
    case DeadZoneChoice::kSymmetric:
      return {ident::DeadZoneFit::kSymmetric};
    case DeadZoneChoice::kAsymmetric:
      return {ident::DeadZoneFit::kAsymmetric};
    case DeadZoneChoice::kAuto:
      break;
  }
  return automatic;
}

bool UsesAuto(const StructureSettings& settings) {
  return settings.orders.empty() &&
         std::find(settings.structures.begin(), settings.structures.end(), "auto") !=
             settings.structures.end();
}

std::vector<analysis::ProcessStructure> ResolveStructures(const StructureSettings& settings) {
  std::vector<analysis::ProcessStructure> chosen;
  auto add = [&chosen](const analysis::ProcessStructure& s) {
    if (std::find(chosen.begin(), chosen.end(), s) == chosen.end()) chosen.push_back(s);
  };
  if (!settings.orders.empty()) {
    std::vector<int> orders = settings.orders;
    std::sort(orders.begin(), orders.end());
    for (const int n : orders) add({n, false, false});
    return chosen;
  }
  for (const std::string& text : settings.structures) {
    if (text != "auto") {
      add(*analysis::ProcessStructure::Parse(text));
      continue;
    }
    for (const analysis::ProcessStructure& s : analysis::AllProcessStructures()) {
      if (!s.zero) add(s);
    }
  }
  return chosen;
}

ident::ComparisonOptions ComparisonOptionsOf(const FitSettings& settings, bool validation_files) {
  ident::ComparisonOptions comparison;
  // Checked as far as the data are not needed (auto's dead zones are added on the data).
  comparison.structures = ResolveStructures(settings.structures);
  comparison.screen = UsesAuto(settings.structures);
  comparison.validation_fraction = validation_files ? 0.0 : settings.validation_fraction;
  comparison.fit.max_delay_s = settings.max_delay_s;
  ParseRobustLoss(settings.robust_loss, comparison.fit);
  comparison.fit.initial = settings.initial;
  std::string why;
  if (!comparison.IsValid(&why)) throw InvalidInput(why);
  return comparison;
}

std::string StructureViolation(const std::string& code) {
  if (code == "auto" || analysis::ProcessStructure::Parse(code)) return {};
  return "'" + code +
         "' is not auto or a structure (P1D, P2D, P3D, P1DZ, P2DZ, P3DZ, P0DI, P1DI, P2DI)";
}

void CheckFitSettings(const FitSettings& s) {
  for (const std::string& code : s.structures.structures) {
    std::string why = StructureViolation(code);
    if (!why.empty()) throw SettingError("structures", std::move(why));
  }
  for (const int order : s.structures.orders) Require("orders", order);
  Require("validation_fraction", s.validation_fraction);
  Require("max_delay_s", s.max_delay_s);
  Require("frf_segment", s.frf_segment);
  Require("Ts", s.columns.Ts);
}

}  // namespace identune::workflow
