#include "identune/ident/selection_rule.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace identune::ident {
namespace {

bool Usable(const ModelAssessment& m, bool converged_only) {
  return m.fit.model.has_value() &&
         (m.fit.termination == FitTermination::kConvergence || !converged_only);
}

// How candidate m fares against candidate n under the rule (selection_rule.h).
struct Verdict {
  bool beats = false;
  double bic_gain = 0.0;           // BIC_n - BIC_m
  double mse_reduction = 0.0;      // 1 - MSE_m / MSE_n, on validation data where there is some
  std::optional<double> evidence;  // N_v ln(MSE_n / MSE_m); absent without validation data
};

Verdict Compare(const ModelAssessment& m, const ModelAssessment& n,
                std::size_t validation_samples) {
  Verdict v;
  v.bic_gain = n.criteria.bic - m.criteria.bic;
  double ratio = std::numeric_limits<double>::quiet_NaN();  // MSE_m / MSE_n
  if (m.fit_validation_percent && n.fit_validation_percent && validation_samples > 0) {
    const double error_m = 100.0 - *m.fit_validation_percent;
    const double error_n = 100.0 - *n.fit_validation_percent;
    if (error_n > 0.0) ratio = (error_m / error_n) * (error_m / error_n);
    v.evidence = ratio > 0.0    ? -static_cast<double>(validation_samples) * std::log(ratio)
                 : ratio == 0.0 ? std::numeric_limits<double>::infinity()
                                : std::numeric_limits<double>::quiet_NaN();
  } else if (n.criteria.mse > 0.0) {
    ratio = m.criteria.mse / n.criteria.mse;
  }
  v.mse_reduction = 1.0 - ratio;
  // NaN comparisons are false: a perfect simpler model is never beaten.
  v.beats = v.bic_gain > kBicEvidence && v.mse_reduction > kMinMseReduction &&
            (!v.evidence || *v.evidence > kValidationEvidence);
  return v;
}

std::string Describe(const Verdict& v) {
  std::string text = v.bic_gain >= 0 ? fmt::format("BIC lower by {:.3g}", v.bic_gain)
                                     : fmt::format("BIC higher by {:.3g}", -v.bic_gain);
  const char* where = v.evidence ? "validation" : "estimation";
  if (std::abs(v.mse_reduction) < 5e-4) {
    text += fmt::format(", {} MSE within 0.05 %", where);
  } else if (std::isfinite(v.mse_reduction)) {
    text += v.mse_reduction >= 0
                ? fmt::format(", {} MSE lower by {:.1f} %", where, 100.0 * v.mse_reduction)
                : fmt::format(", {} MSE higher by {:.1f} %", where, -100.0 * v.mse_reduction);
    if (v.evidence && v.mse_reduction > 0 && std::isfinite(*v.evidence)) {
      text += fmt::format(", validation evidence {:.3g}", *v.evidence);
    }
  }
  return text;
}

}  // namespace

Selection SelectModel(const std::vector<ModelAssessment>& models,
                      const std::vector<std::string>& labels, std::size_t validation_samples,
                      bool converged_only) {
  // Simplest first; among equal complexity, the caller's order.
  std::vector<std::size_t> order(models.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return models[a].fit.free_parameters < models[b].fit.free_parameters;
  });
  const auto at_least_as_complex = [&](std::size_t m, std::size_t n) {
    return m != n && Usable(models[m], converged_only) &&
           models[m].fit.free_parameters >= models[n].fit.free_parameters;
  };
  Selection selection;
  for (const std::size_t n : order) {
    if (!Usable(models[n], converged_only)) continue;
    bool beaten = false;
    for (std::size_t m = 0; m < models.size() && !beaten; ++m) {
      beaten = at_least_as_complex(m, n) && Compare(models[m], models[n], validation_samples).beats;
    }
    if (!beaten) {
      selection.index = n;
      break;
    }
  }
  if (!selection.index) return selection;
  const std::size_t c = *selection.index;

  // The reason: what the chosen candidate does better than the most complex simpler one it
  // beats, and how close the strongest challenger (the lowest BIC among those of as many or
  // more parameters) came.
  std::string reason = labels[c] + ": ";
  std::optional<std::size_t> simpler;
  for (const std::size_t n : order) {
    if (n == c || !Usable(models[n], converged_only) ||
        models[n].fit.free_parameters > models[c].fit.free_parameters) {
      continue;
    }
    if (Compare(models[c], models[n], validation_samples).beats) simpler = n;
  }
  if (simpler) {
    reason += fmt::format("it clearly beats {} ({}); ", labels[*simpler],
                          Describe(Compare(models[c], models[*simpler], validation_samples)));
  }
  std::optional<std::size_t> challenger;
  for (std::size_t m = 0; m < models.size(); ++m) {
    if (at_least_as_complex(m, c) &&
        (!challenger || models[m].criteria.bic < models[*challenger].criteria.bic)) {
      challenger = m;
    }
  }
  reason += "no candidate with as many or more parameters clearly beats it";
  if (challenger) {
    reason += fmt::format(" (closest, {}: {})", labels[*challenger],
                          Describe(Compare(models[*challenger], models[c], validation_samples)));
  }
  selection.reason = std::move(reason);
  return selection;
}

}  // namespace identune::ident
