#include "identune/workflow/models_file.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "identune/analysis/error.h"
#include "identune/analysis/frequency_response.h"
#include "identune/ident/data_features.h"
#include "identune/workflow/choices.h"
#include "identune/workflow/json_util.h"
#include "identune/workflow/setting_rules.h"

namespace identune::workflow {
namespace {

using nlohmann::json;

// Library messages in the terms of the settings (setting_rules.h): a file is read by users
// of the CLI and of Python alike.
json SettingTerms(const std::vector<std::string>& messages) {
  json array = json::array();
  for (const std::string& m : messages) array.push_back(InSettingTerms(m));
  return array;
}

json Numbers(const std::vector<double>& values) {
  json array = json::array();
  for (const double v : values) array.push_back(FiniteOrNull(v));
  return array;
}

// {"parameters": [names], "matrix": [[...], ...]}: the covariance of the model's
// parameters in that order (ident/process_fit.h); null when it could not be computed.
json CovarianceJson(const ident::ProcessFit& fit) {
  if (fit.covariance.empty()) return nullptr;
  json names = json::array(), matrix = json::array();
  for (const auto& p : fit.parameters) names.push_back(p.name);
  for (const auto& row : fit.covariance) matrix.push_back(Numbers(row));
  return {{"parameters", names}, {"matrix", matrix}};
}

// The input characteristic of the model (identity without one).
analysis::InputMap InputOf(const ident::ModelAssessment& m) {
  return m.fit.model ? m.fit.model->input() : analysis::InputMap{};
}

// Fitted (or asked to be fitted, when the fit failed) behind a dead zone.
bool HasDeadZone(const ident::ModelAssessment& m) {
  return m.deadzone != ident::DeadZoneFit::kNone || InputOf(m).deadzone.has_value();
}

// "input": {"offset": u0, "deadzone": {...}}, each part present only where the model has it;
// null for a linear model (model_file.h reads it back).
json InputJson(const analysis::InputMap& input) {
  if (input.IsIdentity()) return nullptr;
  json object = json::object();
  if (input.offset != 0.0) object["offset"] = FiniteOrNull(input.offset);
  if (input.deadzone) {
    object["deadzone"] = {{"lower", FiniteOrNull(input.deadzone->lower)},
                          {"upper", FiniteOrNull(input.deadzone->upper)},
                          {"assumed_symmetric", input.deadzone->assumed_symmetric}};
  }
  return object;
}

json ModelJson(const ident::ModelAssessment& m, const std::vector<std::string>& files) {
  json parameters = json::object(), stddev = json::object();
  for (const ReportedParameter& p : ReportedParameters(m)) {
    parameters[p.name] = FiniteOrNull(p.value);
    stddev[p.name] = FiniteOrNull(p.stddev);
  }
  json experiments = json::array();
  for (std::size_t e = 0; e < m.fit.experiments.size(); ++e) {
    const auto& x = m.fit.experiments[e];
    experiments.push_back(
        {{"file", e < files.size() ? files[e] : ""},
         {"output_offset", FiniteOrNull(x.output_offset)},
         {"output_offset_stddev", FiniteOrNull(x.output_offset_stddev)},
         {"initial_input_level", FiniteOrNull(x.initial_input_level)},
         {"initial_input_level_stddev", FiniteOrNull(x.initial_input_level_stddev)},
         {"initial", InitialName(x.initial)}});
  }
  // No model (the fit failed): null transfer function.
  json num = nullptr, den = nullptr, delay_s = nullptr;
  if (m.fit.model) {
    const analysis::TransferFunction g = m.fit.model->ToTransferFunction();
    num = Numbers(g.num());
    den = Numbers(g.den());
    delay_s = FiniteOrNull(g.delay_s());
  }
  return {
      {"order", m.structure.order()},
      {"structure", m.structure.Code()},
      {"input", m.fit.model ? InputJson(InputOf(m)) : json(nullptr)},
      {"num", num},
      {"den", den},
      {"delay_s", delay_s},
      {"parameters", parameters},
      {"stddev", stddev},
      {"covariance", CovarianceJson(m.fit)},
      {"experiments", experiments},
      {"fit_percent",
       {{"estimation", FiniteOrNull(m.fit_estimation_percent)},
        {"validation", FiniteOrNull(m.fit_validation_percent)}}},
      {"mse", FiniteOrNull(m.criteria.mse)},
      {"aic", FiniteOrNull(m.criteria.aic)},
      {"aicc", FiniteOrNull(m.criteria.aicc)},
      {"bic", FiniteOrNull(m.criteria.bic)},
      {"fpe", FiniteOrNull(m.criteria.fpe)},
      {"residuals",
       {{"autocorrelation_lags_outside_99", m.residuals.autocorrelation_lags_outside},
        {"cross_correlation_lags_outside_99", m.residuals.cross_correlation_lags_outside}}},
      {"solver",
       {{"termination", ident::ToString(m.fit.termination)},
        {"converged", m.fit.termination == ident::FitTermination::kConvergence},
        {"iterations", m.fit.iterations},
        {"final_cost", FiniteOrNull(m.fit.final_cost)},
        {"initial_condition", m.fit.initial_condition_note},
        {"deadzone", m.fit.deadzone_note.empty() ? json(nullptr) : json(m.fit.deadzone_note)}}},
  };
}

// The models' sampled (ZOH) responses on a log grid to the Nyquist frequency, the
// empirical estimate at its own bins with its band, and each model's agreement with it.
json FrequencyResponseJson(const ModelsFileContent& content) {
  const ident::EmpiricalFrequencyResponse& e = *content.empirical;
  const ident::Comparison& c = *content.comparison;
  const double nyquist = std::numbers::pi / content.Ts;
  const double w_low =
      std::min(e.frequency_rad_per_s.front(),
               2.0 * std::numbers::pi / (static_cast<double>(content.samples) * content.Ts));
  const std::vector<double> w = analysis::LogSpace(std::max(w_low, nyquist * 1e-5), nyquist, 200);
  json per_model = json::object(), agreement = json::object();
  for (std::size_t i = 0; i < c.models.size(); ++i) {
    const ident::ModelAssessment& m = c.models[i];
    if (!m.fit.model) continue;
    const analysis::SampledPlant plant(m.fit.model->ToTransferFunction(), content.Ts);
    const analysis::Bode bode = analysis::BodeResponse(plant, w);
    std::vector<double> db(bode.magnitude.size());
    for (std::size_t i = 0; i < db.size(); ++i) db[i] = 20.0 * std::log10(bode.magnitude[i]);
    const std::string key = ModelKey(m);
    per_model[key] = {{"magnitude_db", Numbers(db)}, {"phase_deg", Numbers(bode.phase_deg)}};
    const ident::EstimateAgreement& a = (*content.agreement)[i];
    agreement[key] = {{"reliable_bins", a.reliable_bins},
                      {"inside_band", a.inside_band},
                      {"rms_error_db", FiniteOrNull(a.rms_error_db)},
                      {"rms_error_deg", FiniteOrNull(a.rms_error_deg)}};
  }
  json reliable = json::array();
  for (const std::uint8_t r : e.reliable) reliable.push_back(r != 0);
  return {{"frequency_rad_per_s", Numbers(w)},
          {"models_response", "sampled (ZOH at Ts), as the estimate measures"},
          {"models", per_model},
          {"agreement", agreement},
          {"empirical",
           {{"method", "welch"},
            {"input", content.empirical_input},
            {"frequency_rad_per_s", Numbers(e.frequency_rad_per_s)},
            {"magnitude_db", Numbers(e.magnitude_db)},
            {"phase_deg", Numbers(e.phase_deg)},
            {"coherence", Numbers(e.coherence)},
            {"magnitude_db_low", Numbers(e.magnitude_db_low)},
            {"magnitude_db_high", Numbers(e.magnitude_db_high)},
            {"phase_deg_low", Numbers(e.phase_deg_low)},
            {"phase_deg_high", Numbers(e.phase_deg_high)},
            {"reliable", reliable},
            {"confidence", e.confidence},
            {"segment_samples", e.segment_samples},
            {"segments", e.segments},
            {"effective_averages", FiniteOrNull(e.effective_averages)},
            {"resolution_rad_per_s", FiniteOrNull(e.resolution_rad_per_s)},
            {"segment_limited", e.segment_limited}}}};
}

// The recommended dead-zone model's static characteristic: the effective input v = dz(u)
// against the command u over the recorded input range (kCharacteristicPoints, with the
// thresholds themselves), and the recordings' steady states as points: each settled hold
// (ident::DetectFeatures) at (u, (y - offset_e) / K), K the linear part's static gain and
// offset_e its recording's fitted output offset, which is v wherever the model holds.
constexpr std::size_t kCharacteristicPoints = 101;
json StaticCharacteristicJson(const ident::ModelAssessment& m,
                              const std::vector<ident::IoData>& recordings) {
  const analysis::ProcessModel& model = *m.fit.model;
  const analysis::InputMap& map = model.input();
  double u_min = 0.0, u_max = 0.0;
  for (const ident::IoData& d : recordings) {
    const auto [lo, hi] = std::minmax_element(d.u().begin(), d.u().end());
    u_min = std::min(u_min, *lo);
    u_max = std::max(u_max, *hi);
  }
  std::vector<double> u;
  u.reserve(kCharacteristicPoints + 2);
  for (std::size_t i = 0; i < kCharacteristicPoints; ++i) {
    u.push_back(u_min + (u_max - u_min) * static_cast<double>(i) /
                            static_cast<double>(kCharacteristicPoints - 1));
  }
  for (const double edge : {map.deadzone->lower, map.deadzone->upper}) {
    if (edge > u_min && edge < u_max) u.push_back(edge);
  }
  std::sort(u.begin(), u.end());
  std::vector<double> v(u.size());
  std::transform(u.begin(), u.end(), v.begin(), [&map](double x) { return map(x); });
  json points_u = json::array(), points_v = json::array();
  const std::optional<double> K = model.StaticGain();
  for (std::size_t e = 0; e < recordings.size() && e < m.fit.experiments.size() && K && *K != 0.0;
       ++e) {
    for (const ident::SettledHold& hold : ident::DetectFeatures(recordings[e]).settled) {
      points_u.push_back(FiniteOrNull(hold.u));
      points_v.push_back(FiniteOrNull((hold.y - m.fit.experiments[e].output_offset) / *K));
    }
  }
  return {{"model", ModelKey(m)},
          {"u", Numbers(u)},
          {"v", Numbers(v)},
          {"lower", FiniteOrNull(map.deadzone->lower)},
          {"upper", FiniteOrNull(map.deadzone->upper)},
          {"assumed_symmetric", map.deadzone->assumed_symmetric},
          {"points", {{"u", points_u}, {"v", points_v}}},
          {"points_are",
           "the recordings' settled holds: (u, (y - output offset) / K), K the linear part's "
           "static gain"}};
}

}  // namespace

std::vector<ReportedParameter> ReportedParameters(const ident::ModelAssessment& m) {
  std::vector<ReportedParameter> reported;
  for (const ident::Parameter& p : m.fit.parameters) {
    reported.push_back({p.name, p.value, p.stddev});
  }
  if (!m.fit.experiments.empty()) {
    const ident::ExperimentFit& first = m.fit.experiments.front();
    reported.push_back({"output_offset", first.output_offset, first.output_offset_stddev});
    reported.push_back(
        {"initial_input_level", first.initial_input_level, first.initial_input_level_stddev});
  }
  return reported;
}

std::string ModelName(const ident::ModelAssessment& m) {
  return m.structure.Code() + (HasDeadZone(m) ? " + dead zone" : "");
}

std::string ModelKey(const ident::ModelAssessment& m) {
  const analysis::ProcessStructure& s = m.structure;
  const bool deadzone = HasDeadZone(m);
  if (!s.zero && !s.integrator && !deadzone) return std::to_string(s.order());
  return s.Code() + (deadzone ? "+DZ" : "");
}

ModelsFileContent ModelsContent(const FitStep& step, const std::vector<ident::IoData>& data,
                                const std::vector<std::string>& files) {
  std::size_t samples = 0;
  for (const auto& d : data) samples += d.size();
  return {files,
          samples,
          data.front().Ts(),
          &step.comparison,
          step.empirical ? &*step.empirical : nullptr,
          &step.agreement,
          &data.front(),
          &data,
          step.empirical_input};
}

ModelsFileContent ModelsContent(const FitFilesResult& fitted) {
  return ModelsContent(fitted.step, fitted.data, fitted.names);
}

ModelEntry EntryOf(const ident::ModelAssessment& m) {
  if (!m.fit.model) {
    throw InvalidInput(fmt::format("{}: the fit gave no model", m.structure.Code()));
  }
  ModelEntry entry{m.fit.model->order(), m.fit.model->ToTransferFunction(), InputOf(m)};
  entry.structure = m.structure;
  auto keep = [](std::map<std::string, double>& into, const std::string& name,
                 const std::optional<double>& v) {
    if (v && std::isfinite(*v)) into[name] = *v;
  };
  for (const auto& p : m.fit.parameters) {
    keep(entry.parameters, p.name, p.value);
    keep(entry.stddev, p.name, p.stddev);
  }
  const ident::ExperimentFit& first = m.fit.experiments.front();
  keep(entry.parameters, "output_offset", first.output_offset);
  keep(entry.stddev, "output_offset", first.output_offset_stddev);
  keep(entry.parameters, "initial_input_level", first.initial_input_level);
  keep(entry.stddev, "initial_input_level", first.initial_input_level_stddev);
  if (!m.fit.covariance.empty()) {
    for (const auto& p : m.fit.parameters) entry.covariance_names.push_back(p.name);
    entry.covariance = m.fit.covariance;
  }
  // As the reader takes it: the validation fit when recorded, else the estimation one.
  for (const std::optional<double> fit :
       {std::optional<double>(m.fit_estimation_percent), m.fit_validation_percent}) {
    if (fit && std::isfinite(*fit)) entry.fit_percent = *fit;
  }
  return entry;
}

std::string FormatModelsFile(const ModelsFileContent& content) {
  const ident::Comparison& c = *content.comparison;
  json models = json::array();
  for (const auto& m : c.models) models.push_back(ModelJson(m, content.files));
  json root = {
      {"identune", IDENTUNE_VERSION},
      {"data",
       {{"files", content.files},
        {"samples", content.samples},
        {"Ts_s", FiniteOrNull(content.Ts)},
        {"estimation_samples", c.estimation_samples},
        {"validation_samples", c.validation_samples}}},
      {"models", models},
      {"selected_order", c.models[c.selected_index].structure.order()},
      {"selected_structure", c.models[c.selected_index].structure.Code()},
      {"selected_model", c.selected_index},
      {"selected_key", ModelKey(c.models[c.selected_index])},
      {"selection_reason", c.reason},
      {"selection_rule", ident::kSelectionRule},
      {"warnings", SettingTerms(c.warnings)},
  };
  // auto's candidates that were not fitted on the whole record (ident/model_comparison.h).
  json screened = json::array();
  for (const ident::ScreenedOut& out : c.screened_out) {
    screened.push_back({{"candidate", out.label},
                        {"structure", out.structure.Code()},
                        {"deadzone", out.deadzone != ident::DeadZoneFit::kNone},
                        {"reason", out.reason}});
  }
  root["screened_out"] = std::move(screened);
  if (content.first_recording != nullptr) {
    const ident::IoData& d = *content.first_recording;
    constexpr std::size_t kMaxPoints = 4000;
    const std::size_t stride = (d.size() + kMaxPoints - 1) / kMaxPoints;
    auto every = [stride](const std::vector<double>& v) {
      std::vector<double> out;
      for (std::size_t k = 0; k < v.size(); k += stride) out.push_back(v[k]);
      return Numbers(out);
    };
    std::vector<double> time(d.size());
    for (std::size_t k = 0; k < d.size(); ++k) time[k] = static_cast<double>(k) * d.Ts();
    json simulated = json::object(), residuals = json::object();
    for (const auto& m : c.models) {
      if (!m.fit.model) continue;
      const std::string key = ModelKey(m);
      simulated[key] = every(ident::SimulateFit(m.fit, 0, d));
      residuals[key] = {{"autocorrelation", Numbers(m.residuals.autocorrelation)},
                        {"band_99", FiniteOrNull(m.residuals.band_99)}};
    }
    root["recording"] = {{"file", content.files.empty() ? "" : content.files.front()},
                         {"stride", stride},
                         {"estimation_samples",
                          c.estimation_samples / std::max<std::size_t>(1, content.files.size())},
                         {"time_s", every(time)},
                         {"u", every(d.u())},
                         {"y", every(d.y())},
                         {"simulated", simulated},
                         {"residuals", residuals}};
  }
  if (content.empirical != nullptr) root["frequency_response"] = FrequencyResponseJson(content);
  if (const auto& selected = c.models[c.selected_index];
      selected.fit.model && selected.fit.model->input().deadzone && content.recordings != nullptr) {
    root["static_characteristic"] = StaticCharacteristicJson(selected, *content.recordings);
  }
  return FormatJson(root, 1) + "\n";
}

}  // namespace identune::workflow
