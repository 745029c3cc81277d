#include "identune/analysis/frequency_response.h"

#include <fmt/format.h>

#include <cmath>
#include <complex>
#include <cstddef>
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

namespace {

constexpr double kPi = std::numbers::pi;

void CheckGrid(std::span<const double> frequency_rad_per_s) {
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
}

// Magnitude and continuous phase of rational(w) e^(-j w delay_s) along the grid: the
// rational part is unwrapped from point to point, the delay's phase is exact.
template <typename Rational>
Bode UnwrappedBode(std::span<const double> frequency_rad_per_s, double delay_s,
                   const Rational& rational) {
  Bode bode;
  bode.frequency_rad_per_s.assign(frequency_rad_per_s.begin(), frequency_rad_per_s.end());
  bode.magnitude.reserve(frequency_rad_per_s.size());
  bode.phase_deg.reserve(frequency_rad_per_s.size());
  double previous_phase = 0.0;  // of the rational part [rad], unwrapped
  for (std::size_t k = 0; k < frequency_rad_per_s.size(); ++k) {
    const std::complex<double> value = rational(frequency_rad_per_s[k]);
    double phase = std::arg(value);
    if (k > 0) phase += 2.0 * kPi * std::round((previous_phase - phase) / (2.0 * kPi));
    previous_phase = phase;
    bode.magnitude.push_back(std::abs(value));
    const double delay_phase = -frequency_rad_per_s[k] * delay_s;
    bode.phase_deg.push_back((phase + delay_phase) * 180.0 / kPi);
  }
  return bode;
}

}  // namespace

Bode BodeResponse(const TransferFunction& g, std::span<const double> frequency_rad_per_s) {
  CheckGrid(frequency_rad_per_s);
  return UnwrappedBode(frequency_rad_per_s, g.delay_s(), [&g](double w) {
    const std::complex<double> jw(0.0, w);
    return EvaluatePolynomial(g.num(), jw) / EvaluatePolynomial(g.den(), jw);
  });
}

Bode BodeResponse(const SampledPlant& plant, std::span<const double> frequency_rad_per_s) {
  CheckGrid(frequency_rad_per_s);
  const double nyquist = kPi / plant.Ts();
  if (!frequency_rad_per_s.empty() && frequency_rad_per_s.back() > nyquist * (1.0 + 1e-12)) {
    throw InvalidInput(fmt::format("frequency {} rad/s is above the Nyquist frequency {} rad/s",
                                   frequency_rad_per_s.back(), nyquist));
  }
  const double whole_delay = plant.delay_samples();
  return UnwrappedBode(frequency_rad_per_s, whole_delay * plant.Ts(), [&](double w) {
    const double angle = w * plant.Ts();
    return plant.Evaluate(std::polar(1.0, angle)) * std::polar(1.0, whole_delay * angle);
  });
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
