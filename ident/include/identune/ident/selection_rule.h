// The recommendation rule of FitAndCompare (model_comparison.h, kSelectionRule): the
// simplest fitted candidate that no candidate of as many or more parameters clearly beats.
//
// Candidate m clearly beats candidate n (p_m >= p_n free parameters, m != n) when the
// evidence for m is strong on the estimation data and confirmed on fresh data:
//   (1) BIC:        BIC_n - BIC_m > kBicEvidence;
//   (2) validation: N_v ln(MSE_n / MSE_m) > kValidationEvidence, with N_v the validation
//                   samples (twice the Gaussian log-likelihood ratio on data the fits did
//                   not see, so no parameter penalty), and
//   (3) relevance:  MSE_m < (1 - kMinMseReduction) MSE_n on validation data.
// Without validation data, (2) is dropped and (3) uses the estimation MSE.
//
// Why these three. (1) and (2) scale with the evidence: a real extra lag on 10^4 samples
// gives differences of hundreds, a pole fitted to noise gives a BIC difference of about
// -ln N per parameter and a validation ratio near 1. Both grow with N for any real effect,
// however small, so with 10^5..10^6 samples they would add a pole for a 0.1 % gain: (3)
// asks that the gain matter. The validation MSE ratio is computed from the fit percentages
// (the same validation data: MSE_m / MSE_n = ((100 - fit_m) / (100 - fit_n))^2).
// Candidates of equal complexity but different structure compete by the same test (there
// (1) is pure fit); the strict BIC inequality makes "clearly beats" acyclic, so a candidate
// with the lowest BIC is never beaten and a usable candidate always exists when any fit
// converged.
//
//   const Selection s = SelectModel(comparison.models, {"order 1", "order 2"}, n_v);
//   if (s.index) use(comparison.models[*s.index]);  // s.reason: "order 2: ..."
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "identune/ident/model_comparison.h"

namespace identune::ident {

inline constexpr double kBicEvidence = 10.0;         ///< "very strong" on Kass-Raftery's scale
inline constexpr double kValidationEvidence = 10.0;  ///< the same bar on validation data
inline constexpr double kMinMseReduction = 0.02;     ///< 2 % of the simpler model's MSE

struct Selection {
  /// The recommended candidate; std::nullopt when no candidate converged with a model.
  std::optional<std::size_t> index;
  /// Why, starting with the candidate's label ("order 2: ..."); empty without an index.
  std::string reason;
};

/// Applies the rule to `models` (the candidates, any order). `labels[i]` names candidate i
/// in the reason ("order 2", "P2D"); complexity is `fit.free_parameters`, the BIC
/// `criteria.bic`, the validation score `fit_validation_percent` (scored on
/// `validation_samples` samples). A candidate without a converged fit and a model neither
/// is recommended nor beats another; with `converged_only` false, every candidate with a
/// model competes (FitAndCompare's fallback when none converged). @pre labels.size() ==
/// models.size().
Selection SelectModel(const std::vector<ModelAssessment>& models,
                      const std::vector<std::string>& labels, std::size_t validation_samples,
                      bool converged_only = true);

}  // namespace identune::ident
