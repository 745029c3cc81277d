#include "identune/analysis/frequency_response.h"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "identune/analysis/error.h"

namespace identune::analysis {

std::vector<std::complex<double>> FrequencyResponse(const TransferFunction& g,
                                                    std::span<const double> frequency_rad_per_s) {
  std::vector<std::complex<double>> response;
  response.reserve(frequency_rad_per_s.size());
  for (const double w : frequency_rad_per_s) response.push_back(g.Evaluate({0.0, w}));
  return response;
}

Bode BodeResponse(const TransferFunction& g, std::span<const double> frequency_rad_per_s) {
  for (std::size_t k = 0; k < frequency_rad_per_s.size(); ++k) {
    const double w = frequency_rad_per_s[k];
    if (!std::isfinite(w) || w < 0.0) {
      throw InvalidInput(
          fmt::format("frequency {} rad/s at index {} is not finite and >= 0", w, k));
    }
    if (k > 0 && w <= frequency_rad_per_s[k - 1]) {
      throw InvalidInput(fmt::format("frequency grid is not increasing at index {}", k));
    }
  }
  Bode bode;
  bode.frequency_rad_per_s.assign(frequency_rad_per_s.begin(), frequency_rad_per_s.end());
  bode.magnitude.reserve(frequency_rad_per_s.size());
  bode.phase_deg.reserve(frequency_rad_per_s.size());
  constexpr double kPi = std::numbers::pi;
  double previous_phase = 0.0;  // of the rational part [rad], unwrapped
  for (std::size_t k = 0; k < frequency_rad_per_s.size(); ++k) {
    const std::complex<double> jw(0.0, frequency_rad_per_s[k]);
    const std::complex<double> rational =
        EvaluatePolynomial(g.num(), jw) / EvaluatePolynomial(g.den(), jw);
    double phase = std::arg(rational);
    if (k > 0) phase += 2.0 * kPi * std::round((previous_phase - phase) / (2.0 * kPi));
    previous_phase = phase;
    bode.magnitude.push_back(std::abs(rational));
    const double delay_phase = -frequency_rad_per_s[k] * g.delay_s();
    bode.phase_deg.push_back((phase + delay_phase) * 180.0 / kPi);
  }
  return bode;
}

std::vector<double> LogSpace(double first, double last, int count) {
  if (!(first > 0.0) || !(last > first) || !std::isfinite(last) || count < 2) {
    throw InvalidInput(fmt::format(
        "LogSpace needs 0 < first < last and count >= 2, got first {}, last {}, count {}", first,
        last, count));
  }
  std::vector<double> w(static_cast<std::size_t>(count));
  const double lo = std::log10(first);
  const double step = (std::log10(last) - lo) / (count - 1);
  for (int i = 0; i < count; ++i) w[static_cast<std::size_t>(i)] = std::pow(10.0, lo + step * i);
  w.front() = first;
  w.back() = last;
  return w;
}

}  // namespace identune::analysis
