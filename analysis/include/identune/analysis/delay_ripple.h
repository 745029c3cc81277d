// The deadtime's ripple in a continuous loop's closed-loop magnitudes, where a frequency
// grid samples it too sparsely to find its tops.
//
// L(jw) = R(jw) e^(-j w theta): the deadtime turns L's phase by theta per rad/s beyond
// its rational part R. A closed-loop magnitude m(w) = g(w)/|1 + L(jw)| whose numerator has
// no such ripple (g = 1 for |S|, |L| for |T|, |C| for |C S|; |L| = |R|) ripples with the
// period 2 pi/theta in w between g/(1 + |L|) and g/(1 - |L|). On a logarithmic grid the
// ripple outgrows the steps as w rises: a relative-degree-1 plant with a deadtime keeps |L|
// up to high frequencies, where the grid then holds a few points per ripple or fewer, and
// the grid's largest value can fall well below the supremum (a PI-D on a delayed
// first-order plant: Mks 3.8 % low). There, for |L| < 1, the envelope
//   E(w) = g(w)/(1 - |L(jw)|) >= m(w)
// has no ripple, and m meets it where arg L = pi (mod 2 pi), once per period. So a peak
// search takes E's largest value on the grid's coarse part as a bound, and where that
// bound exceeds the peak found, the tops of the ripples nearest E's maximiser (RippleTop).
//
//   if (RippleUnresolved(w[i - 1], w[i + 1], theta)) bound = max(bound, RippleEnvelope(g, |L|));
//   if (bound > peak) peak = RippleTop(m, E, L, argmax_E, theta, peak, 1e-9).value;
#pragma once

#include <cmath>
#include <complex>
#include <functional>

namespace identune::analysis {

/// Whether a grid whose neighbours of a point lie at w_before and w_after samples the
/// ripple of a deadtime theta [s] by fewer than sixteen points per period (then its grid
/// values may miss the ripple's tops, and its largest need not lie beside the highest top).
inline bool RippleUnresolved(double w_before, double w_after, double theta) {
  constexpr double kEighthTurn = 0.7853981633974483;  // two steps: an eighth of a period
  return theta * (w_after - w_before) > kEighthTurn;
}

/// E = g/(1 - |L|), the ripple's envelope (+inf where |L| >= 1: no bound).
inline double RippleEnvelope(double g, double loop_magnitude) {
  return loop_magnitude < 1.0 ? g / (1.0 - loop_magnitude) : HUGE_VAL;
}

struct RipplePeak {
  double value = 0.0;
  double frequency_rad_per_s = 0.0;
};

/// The largest ripple top of m above `floor` near w0, where the envelope E (envelope(w):
/// m's bound, delay_ripple.h's E) peaks: the tops at the alignments arg L = pi (mod 2 pi)
/// from w0 outwards, a period 2 pi/theta apart, each m's maximum over the half-period each
/// side of its alignment (trough to trough) by golden-section search to `log_tolerance` in
/// ln w; each side ends where E at the bracket's near end no longer exceeds the best so far
/// (no top beyond can: m <= E, and E falls away from its peak). {floor, 0} if none exceeds
/// it. `loop` is L(jw); theta > 0 and w0 theta >= 2 pi (the ripple regime).
RipplePeak RippleTop(const std::function<double(double)>& m,
                     const std::function<double(double)>& envelope,
                     const std::function<std::complex<double>(double)>& loop, double w0,
                     double theta, double floor, double log_tolerance);

}  // namespace identune::analysis
