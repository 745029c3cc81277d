#include "identune/analysis/delay_ripple.h"

#include <cmath>
#include <numbers>

#include "identune/analysis/frequency_search.h"

namespace identune::analysis {

RipplePeak RippleTop(const std::function<double(double)>& m,
                     const std::function<double(double)>& envelope,
                     const std::function<std::complex<double>(double)>& loop, double w0,
                     double theta, double floor, double log_tolerance) {
  constexpr double kPi = std::numbers::pi;
  constexpr int kMostRipples = 64;  // each side; E falls away long before in practice
  const double period = 2.0 * kPi / theta;
  // L's phase falls by about theta per rad/s (the rational part turns far slower in the
  // ripple regime), so the alignment arg L = pi nearest w0 lies wrap(arg L(w0) - pi)/theta
  // above it.
  double shift = std::arg(loop(w0)) - kPi;  // in (-2 pi, 0]
  if (shift <= -kPi) shift += 2.0 * kPi;
  const double aligned = w0 + shift / theta;
  RipplePeak best{floor, 0.0};
  const auto top = [&](double centre) {
    const double lo = centre - 0.5 * period, hi = centre + 0.5 * period;
    if (!(lo > 0.0)) return;
    // From trough to trough: one top, so m is unimodal on the bracket.
    const double w = MaximizeFrequency(m, lo, hi, log_tolerance);
    const double value = m(w);
    if (value > best.value) best = {value, w};
  };
  top(aligned);
  for (const double side : {-1.0, 1.0}) {
    for (int k = 1; k <= kMostRipples; ++k) {
      const double centre = aligned + side * k * period;
      // E at the bracket's end towards w0 bounds every top from here on.
      if (!(envelope(centre - side * 0.5 * period) > best.value)) break;
      top(centre);
    }
  }
  return best;
}

}  // namespace identune::analysis
