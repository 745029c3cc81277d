#include "render/comparison_printer.h"

#include <fmt/format.h>

#include <iterator>
#include <optional>
#include <utility>

#include "identune/workflow/flag_names.h"
#include "identune/workflow/models_file.h"
#include "identune/workflow/text_format.h"

namespace identune::cli {
namespace {

std::string PlusMinus(double value, const std::optional<double>& stddev) {
  return stddev
             ? fmt::format("{} ± {}", workflow::FormatNumber(value), fmt::format("{:.2g}", *stddev))
             : fmt::format("{} ± ?", workflow::FormatNumber(value));
}

}  // namespace

std::string FormatComparison(const ident::Comparison& c, const std::vector<ident::IoData>& data) {
  fmt::memory_buffer out;
  auto add = [&]<typename... Args>(fmt::format_string<Args...> format, Args&&... args) {
    fmt::format_to(std::back_inserter(out), format, std::forward<Args>(args)...);
  };
  add("{} recording(s), Ts {} s; {} estimation samples, {} validation samples\n", data.size(),
      workflow::FormatNumber(data.front().Ts()), c.estimation_samples, c.validation_samples);
  for (std::size_t i = 0; i < c.models.size(); ++i) {
    const ident::ModelAssessment& m = c.models[i];
    if (!m.fit.model) {
      add("\n{}: no model ({}: {})\n", workflow::ModelName(m), ident::ToString(m.fit.termination),
          m.fit.message);
      continue;
    }
    add("\n{}{}: {}\n", workflow::ModelName(m), i == c.selected_index ? " (recommended)" : "",
        workflow::FormatTransferFunction(m.fit.model->ToTransferFunction()));
    std::string parameters;
    for (const auto& p : m.fit.parameters) {
      parameters += fmt::format("  {} {}", p.name, PlusMinus(p.value, p.stddev));
    }
    add("  parameters:{}\n", parameters);
    for (std::size_t e = 0; e < m.fit.experiments.size(); ++e) {
      const auto& x = m.fit.experiments[e];
      if (m.structure.integrator) {  // starts at rest with the input at u0 (process_fit.h)
        add("  recording {}: initial output {} (at rest, the input at u0)\n", e + 1,
            PlusMinus(x.output_offset, x.output_offset_stddev));
        continue;
      }
      add("  recording {}: output offset {}, initial input level {}\n", e + 1,
          PlusMinus(x.output_offset, x.output_offset_stddev),
          x.initial == ident::InitialCondition::kEstimate
              ? PlusMinus(x.initial_input_level, x.initial_input_level_stddev)
              : workflow::FormatNumber(x.initial_input_level) + " (fixed)");
    }
    add("  fit {:.2f} % estimation, {} validation; MSE {}, AIC {}, AICc {}, BIC {}, FPE {}\n",
        m.fit_estimation_percent,
        m.fit_validation_percent ? fmt::format("{:.2f} %", *m.fit_validation_percent) : "no",
        workflow::FormatNumber(m.criteria.mse), workflow::FormatNumber(m.criteria.aic),
        workflow::FormatNumber(m.criteria.aicc), workflow::FormatNumber(m.criteria.bic),
        workflow::FormatNumber(m.criteria.fpe));
    add("  residuals: {} of 25 autocorrelation lags and {} of 51 input cross-correlation lags "
        "outside "
        "the 99 % band\n",
        m.residuals.autocorrelation_lags_outside, m.residuals.cross_correlation_lags_outside);
    add("  solver: {}, {} iterations; {}\n", ident::ToString(m.fit.termination), m.fit.iterations,
        m.fit.initial_condition_note);
    if (!m.fit.deadzone_note.empty()) add("  {}\n", m.fit.deadzone_note);
  }
  for (const ident::ScreenedOut& out : c.screened_out) {
    add("\n{}: not fitted on the whole record: {}\n", out.label, out.reason);
  }
  add("\nrecommended: {}\n", c.reason);
  for (const std::string& w : c.warnings) add("warning: {}\n", workflow::InFlagTerms(w));
  return fmt::to_string(out);
}

std::string FormatAgreement(const ident::Comparison& c,
                            const ident::EmpiricalFrequencyResponse& estimate,
                            const std::vector<ident::EstimateAgreement>& agreement) {
  std::string line = fmt::format(
      "frequency response (Welch, {} segments of {} samples, {:.0f} % band): ", estimate.segments,
      estimate.segment_samples, 100.0 * estimate.confidence);
  const char* separator = "";
  for (std::size_t i = 0; i < c.models.size(); ++i) {
    if (!c.models[i].fit.model) continue;
    const ident::EstimateAgreement& a = agreement[i];
    if (a.reliable_bins == 0) return line + "no reliable frequency\n";
    line += fmt::format(
        "{}{} inside at {} of {} reliable frequencies (rms {:.2g} dB, "
        "{:.2g} deg)",
        separator, workflow::ModelName(c.models[i]), a.inside_band, a.reliable_bins, a.rms_error_db,
        a.rms_error_deg);
    separator = "; ";
  }
  return line + "\n";
}

}  // namespace identune::cli
