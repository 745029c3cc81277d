// Information criteria for choosing between fitted models of different complexity: a
// model with more parameters always fits the estimation data at least as well, so the
// residual sum of squares alone favours over-fitting. Each criterion adds a penalty that
// grows with the number of estimated parameters; among models fitted to the same data,
// the one with the smallest value is preferred (for every criterion here).
//
//   const InformationCriteria ic = ComputeInformationCriteria(ssr, data.size(), 4);
//   // e.g. first order plus deadtime: K, tau, theta and an offset -> 4 parameters
//
// The formulas are MATLAB's (`aic`, `fpe`, and the `Report.Fit` fields of an estimated
// model) for one output, with N samples, d estimated parameters and the loss
//   V = SSR / N                                                  (mean squared error)
//   AIC  = N ln V + 2 d + N (ln 2 pi + 1)                        (Akaike; raw AIC)
//   AICc = AIC + 2 d (d + 1) / (N - d - 1)                       (small-sample corrected)
//   BIC  = N ln V + d ln N + N (ln 2 pi + 1)                     (Schwarz / Bayesian)
//   FPE  = V (1 + d / N) / (1 - d / N)                           (final prediction error)
// AIC, AICc and BIC are -2 times the maximised Gaussian log-likelihood plus a penalty;
// the constant N (ln 2 pi + 1) does not change a ranking but makes the numbers comparable
// with MATLAB's. FPE is in the squared unit of the output, the others are dimensionless
// (but shift with the output unit: only differences between models mean anything).
//
// WARNING: compare values only between models fitted to the same samples (same N, same
// output scaling). The criteria assume independent Gaussian residuals; check that with
// TestResiduals (residual_analysis.h) before trusting a ranking. BIC penalises parameters
// more than AIC once N > e^2 (about 8), so it picks lower orders on long records.
#pragma once

#include <cstddef>

namespace identune::ident {

/// The criteria of one fitted model. All finite (see ComputeInformationCriteria).
struct InformationCriteria {
  double mse = 0.0;   ///< V = SSR / N [output unit^2]; 0 for a perfect fit
  double aic = 0.0;   ///< Akaike information criterion (raw, MATLAB's `aic(sys)`)
  double aicc = 0.0;  ///< AIC corrected for small samples (MATLAB's `aic(sys, 'AICc')`)
  double bic = 0.0;   ///< Bayesian (Schwarz) information criterion
  double fpe = 0.0;   ///< Akaike's final prediction error [output unit^2]
};

/// The loss below which V is clamped inside the logarithms: ln V never sees 0, so a
/// perfect fit (SSR = 0) gives large negative but finite AIC, AICc and BIC, and two
/// perfect fits are ranked by their penalty terms alone. `mse` and `fpe` are not clamped.
inline constexpr double kInformationCriteriaLossFloor = 1e-300;

/// AIC, AICc, BIC and FPE from a fit's residual sum of squares.
/// @param sum_squared_residuals SSR = sum_k (y[k] - y_model[k])^2 [output unit^2],
///        finite and >= 0.
/// @param samples N, the number of residuals in the sum.
/// @param parameters d, the number of estimated parameters (>= 0), including offsets,
///        deadtime and initial states that were fitted.
/// @throws identune::InvalidInput if SSR is negative or not finite, d is negative, or
///         N <= d + 1 (AICc and FPE are undefined there).
InformationCriteria ComputeInformationCriteria(double sum_squared_residuals, std::size_t samples,
                                               int parameters);

}  // namespace identune::ident
