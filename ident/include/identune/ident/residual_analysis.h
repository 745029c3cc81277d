// Whiteness and independence tests of a fitted model's residuals, as MATLAB's `resid`.
// A model that has captured everything predictable in the data leaves residuals that are
// white (uncorrelated with their own past: no unmodelled dynamics of the noise) and
// uncorrelated with past inputs (no unmodelled dynamics of the plant: wrong order, wrong
// deadtime). Correlations outside the confidence band point at what the model misses.
//
//   const ResidualTest test = TestResiduals(residuals, data.u());   // lags up to 25
//   if (test.cross_correlation_lags_outside > 0) { /* the plant model is incomplete */ }
//
// With e the residual and u the input, both with their means removed, and N samples:
//   r_e(tau)  = sum_{k=0}^{N-1-tau} e[k+tau] e[k] / sum_k e[k]^2,           tau = 0..M
//   r_eu(tau) = sum_k e[k+tau] u[k] / sqrt(sum_k e[k]^2 sum_k u[k]^2),     tau = -M..M
// where the sum for r_eu runs over the k with both indices inside 0..N-1. These are the
// biased estimates (each covariance divided by N, not by N - |tau|), as in `resid`, so
// |r| <= 1 and r_e(0) = 1. Positive tau in r_eu means the residual *follows* the input:
// a residual containing u[k-3] shows up at tau = +3, which says the model misses an
// effect of the input 3 samples back (e.g. its deadtime is too short). Correlation at
// negative tau means the input follows the residual: feedback in the data.
//
// The band: if e is white and independent of u, sqrt(N) r_e(tau) (tau != 0) and
// sqrt(N) r_eu(tau) are asymptotically standard normal, so |r| <= 2.576/sqrt(N) with 99 %
// probability at each lag. About 1 % of lags fall outside by chance (0.25 of 25
// autocorrelation lags, 0.5 of 51 cross-correlation lags on average).
//
// WARNING: the band is valid only under that null hypothesis. For the cross-correlation
// it needs a white residual: if the residual is coloured and the input is coloured too
// (steps, slow PRBS), the spread of r_eu is usually wider than the band and lags fall outside
// although the plant model is right; read the autocorrelation first. Data recorded in
// closed loop correlates residual and later inputs (negative tau) through the controller
// for any model. The test is per lag, not joint: with many lags a few outliers are normal.
#pragma once

#include <span>
#include <vector>

namespace identune::ident {

/// Correlation functions of a residual and how many lags lie outside the 99 % band.
struct ResidualTest {
  /// r_e(tau) for tau = 0..max_lag (index tau); r_e(0) = 1.
  std::vector<double> autocorrelation;
  /// r_eu(tau) for tau = -max_lag..max_lag (index tau + max_lag).
  std::vector<double> cross_correlation;
  /// Half-width of the 99 % confidence band, 2.576 / sqrt(N).
  double band_99 = 0.0;
  /// Number of lags tau = 1..max_lag with |r_e(tau)| > band_99.
  int autocorrelation_lags_outside = 0;
  /// Number of lags tau = -max_lag..max_lag with |r_eu(tau)| > band_99.
  int cross_correlation_lags_outside = 0;
};

/// Residual auto-correlation and input-residual cross-correlation with their 99 % band.
/// @param residuals e[k] = y[k] - y_model[k] [output unit].
/// @param input u[k] [input unit], the same samples.
/// @param max_lag M, the largest lag tested [samples], >= 1.
/// Cost O(N M).
/// @throws identune::InvalidInput if the sizes differ, max_lag < 1, N < 4 max_lag, a value
///         is not finite, or the residual or the input is constant.
ResidualTest TestResiduals(std::span<const double> residuals, std::span<const double> input,
                           int max_lag = 25);

}  // namespace identune::ident
