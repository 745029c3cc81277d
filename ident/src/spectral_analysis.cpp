#include "identune/ident/spectral_analysis.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <string_view>

#include "centred_signal.h"
#include "identune/analysis/error.h"

namespace identune::ident {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// (1/N) sum_k a[k + lag] b[k] over the k with both indices in range; lag >= 0.
double Covariance(const std::vector<double>& a, const std::vector<double>& b, std::size_t lag) {
  return internal::LaggedDot(a, b, lag) / static_cast<double>(a.size());
}

}  // namespace

bool SpectralOptions::IsValid(std::string* why) const {
  if (lag_window < 0 || lag_window == 1) {
    if (why != nullptr) {
      *why = fmt::format("lag_window must be 0 (default) or >= 2, got {}", lag_window);
    }
    return false;
  }
  return true;
}

EmpiricalFrequencyResponse EstimateFrequencyResponse(std::span<const double> u,
                                                     std::span<const double> y, double Ts,
                                                     std::span<const double> frequency_rad_per_s,
                                                     const SpectralOptions& options) {
  if (u.size() != y.size()) {
    throw InvalidInput(
        fmt::format("spectral analysis needs equal records, got {} input and {} output samples",
                    u.size(), y.size()));
  }
  if (!std::isfinite(Ts) || Ts <= 0.0) {
    throw InvalidInput(fmt::format("sample time Ts must be finite and > 0, got {}", Ts));
  }
  std::string why;
  if (!options.IsValid(&why)) throw InvalidInput(why);
  const std::size_t n = u.size();
  std::size_t m = static_cast<std::size_t>(options.lag_window);
  if (m == 0) {
    if (n < 20) {
      throw InvalidInput(fmt::format(
          "spectral analysis needs at least 20 samples for the default lag window, got {}", n));
    }
    m = std::min<std::size_t>(n / 10, 30);
  } else if (2 * m >= n) {
    throw InvalidInput(fmt::format("lag window M = {} must be below N/2 = {} (N = {} samples)", m,
                                   static_cast<double>(n) / 2.0, n));
  }
  const double nyquist = std::numbers::pi / Ts;
  for (std::size_t i = 0; i < frequency_rad_per_s.size(); ++i) {
    const double w = frequency_rad_per_s[i];
    if (!std::isfinite(w) || w <= 0.0 || w > nyquist * (1.0 + 1e-12)) {
      throw InvalidInput(fmt::format(
          "frequency[{}] = {} rad/s is outside (0, pi/Ts = {}] (Ts = {} s)", i, w, nyquist, Ts));
    }
  }
  const std::vector<double> uc = internal::Centred(u, "input", "spectral analysis");
  const std::vector<double> yc = internal::Centred(y, "output", "spectral analysis");

  // Windowed covariances; W(M) = 0, so lags 0..M-1 are enough.
  std::vector<double> wru(m), wry(m), wryu_pos(m), wryu_neg(m);
  for (std::size_t tau = 0; tau < m; ++tau) {
    const double window =
        0.5 *
        (1.0 + std::cos(std::numbers::pi * static_cast<double>(tau) / static_cast<double>(m)));
    wru[tau] = window * Covariance(uc, uc, tau);
    wry[tau] = window * Covariance(yc, yc, tau);
    wryu_pos[tau] = window * Covariance(yc, uc, tau);  // R_yu(+tau)
    wryu_neg[tau] = window * Covariance(uc, yc, tau);  // R_yu(-tau) = R_uy(tau)
  }

  EmpiricalFrequencyResponse result;
  result.lag_window = static_cast<int>(m);
  const std::size_t count = frequency_rad_per_s.size();
  result.frequency_rad_per_s.assign(frequency_rad_per_s.begin(), frequency_rad_per_s.end());
  result.response.resize(count);
  result.magnitude_db.resize(count);
  result.phase_deg.resize(count);
  result.coherence.resize(count);
  bool have_previous = false;
  double previous_phase_rad = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const double theta = frequency_rad_per_s[i] * Ts;  // rad/sample
    double phi_u = wru[0], phi_y = wry[0];
    double yu_re = wryu_pos[0], yu_im = 0.0;
    for (std::size_t tau = 1; tau < m; ++tau) {
      const double c = std::cos(theta * static_cast<double>(tau));
      const double s = std::sin(theta * static_cast<double>(tau));
      phi_u += 2.0 * wru[tau] * c;
      phi_y += 2.0 * wry[tau] * c;
      // R(+tau) e^{-i theta tau} + R(-tau) e^{+i theta tau}.
      yu_re += (wryu_pos[tau] + wryu_neg[tau]) * c;
      yu_im += (wryu_neg[tau] - wryu_pos[tau]) * s;
    }
    const std::complex<double> phi_yu(yu_re, yu_im);
    if (!(phi_u > 0.0)) {
      result.response[i] = {kNan, kNan};
      result.magnitude_db[i] = kNan;
      result.phase_deg[i] = kNan;
      result.coherence[i] = 0.0;
      continue;
    }
    const std::complex<double> g = phi_yu / phi_u;
    result.response[i] = g;
    result.magnitude_db[i] = 20.0 * std::log10(std::abs(g));
    result.coherence[i] =
        phi_y > 0.0 ? std::clamp(std::norm(phi_yu) / (phi_u * phi_y), 0.0, 1.0) : 0.0;
    double phase_rad = std::arg(g);
    if (have_previous) {
      // The branch nearest the previous phase: the step lies in [-pi, pi).
      phase_rad -= 2.0 * std::numbers::pi *
                   std::floor((phase_rad - previous_phase_rad + std::numbers::pi) /
                              (2.0 * std::numbers::pi));
    }
    previous_phase_rad = phase_rad;
    have_previous = true;
    result.phase_deg[i] = phase_rad * 180.0 / std::numbers::pi;
  }
  return result;
}

}  // namespace identune::ident
