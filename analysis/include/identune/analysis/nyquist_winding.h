// The Nyquist criterion's two halves, shared by every loop test in identune (AnalyzeLoop,
// AnalyzeSampledLoop and the tuner's LoopScreen): the open-loop poles that count (strictly
// unstable ones, and the integrators the contour goes around), and the clockwise
// encirclements of -1 by L from the turn of 1 + L along a frequency grid.
//
//   const OpenLoopPoles p =
//       ContinuousOpenLoopPoles(FindRoots(loop.num()), FindRoots(loop.den()));
//   const double turn = TurnAlongGrid(w, on_grid, at);   // 1 + L from w[0] to w.back()
//   const int n = ClockwiseEncirclements(L(w[0]), w[0], p.integrators(), turn, 1 + L(w.back()));
//   const bool stable = p.unstable + n == 0;             // Z = P + N
//
// Math. The contour runs up the imaginary axis (or around the unit circle, z = e^(j w Ts)),
// indented to the right of s = 0 (outside z = 1), and closes at infinity. With n the net
// integrators (poles minus zeros at s = 0), L ~ K0/(j w)^n as w -> 0+, so 1 + L starts at
// the phase -n pi/2 (minus pi for K0 < 0) when n > 0, at arg(1 + L(0)) when n = 0, and at 0
// when n < 0 (a zero at the origin: L(0) = 0, nothing to go around). Each net integrator's
// indentation turns L by -pi; zeros at the origin need none. The grid ends at a frequency W
// beyond which |L| < 1 (on the rest of the contour too: a strictly proper L, or a biproper
// one with |L(inf)| < 1 and the deadtime's |e^(-s theta)| <= 1 in the right half plane), so
// 1 + L stays in the disc of radius 1 around 1 from j W over infinity to -j W: that piece
// turns by exactly arg(conj(f)/f), f = 1 + L(j W) (principal value; also right for a
// biproper loop without deadtime, which sits at 1 + L(inf) there). So, with T the turn
// from 0+ to W,
//   N = -(2 T + arg(conj(f)/f) - pi max(n, 0)) / (2 pi)   (clockwise)
// and the closed loop has Z = P + N poles in the right half plane (outside the unit circle).
#pragma once

#include <cmath>
#include <complex>
#include <numbers>
#include <span>
#include <type_traits>
#include <vector>

#include "identune/analysis/discretization.h"

namespace identune::analysis {

/// Open-loop poles as the Nyquist criterion counts them.
struct OpenLoopPoles {
  int unstable = 0;      ///< strictly in the right half plane (outside the unit circle)
  int origin_poles = 0;  ///< at s = 0 (z = 1), with multiplicity
  int origin_zeros = 0;  ///< zeros there (continuous loops only)
  /// Net integrators n, negative for a zero at the origin.
  int integrators() const { return origin_poles - origin_zeros; }
};

/// The roots of a polynomial (descending powers), the exact ones at 0 counted apart: its
/// trailing zero coefficients, and roots within 1e-12 of the coefficients' scale (a PID's
/// 1/s or an integrating plant; root finding alone would split a double root at 0 into
/// +-1e-8 j by rounding).
struct PolynomialRoots {
  int at_origin = 0;
  std::vector<std::complex<double>> others;
};
PolynomialRoots FindRoots(const std::vector<double>& descending);

/// A continuous L(s) from the roots of its numerator and denominator (FindRoots): origin
/// poles and zeros, and the right-half-plane poles.
/// @throws identune::InvalidInput for a pole on the imaginary axis other than s = 0.
OpenLoopPoles ContinuousOpenLoopPoles(const PolynomialRoots& zeros, const PolynomialRoots& poles);

/// The ZOH plant's poles (eigenvalues of Phi): z = 1 (within 1e-9) as integrators, outside
/// the unit circle as unstable. @throws identune::InvalidInput for a pole on the unit
/// circle other than z = 1.
OpenLoopPoles SampledOpenLoopPoles(const SampledPlant& plant);

/// Whether the step a -> b turns by more than 30 degrees (or reverses): then the turn is
/// ambiguous and the interval must be subdivided.
inline bool TurnsFar(std::complex<double> a, std::complex<double> b) {
  const double dot = a.real() * b.real() + a.imag() * b.imag();
  return dot <= 0.0 || dot * dot < 0.75 * std::norm(a) * std::norm(b);
}

/// Whether the step a -> b (short: !TurnsFar) crosses the negative real axis, where
/// atan2 jumps by 2 pi: +1 from the upper to the lower half, -1 the other way, else 0.
inline int CutCrossing(std::complex<double> a, std::complex<double> b) {
  if (a.real() >= 0.0 && b.real() >= 0.0) return 0;
  const bool a_upper = !std::signbit(a.imag()), b_upper = !std::signbit(b.imag());
  if (a_upper == b_upper) return 0;
  return a_upper ? 1 : -1;
}

/// The total turn [rad] of f = 1 + L along the increasing grid w: on_grid(i) = f(w[i]),
/// at(x) = f(x) for any x (used to subdivide, at geometric midpoints up to 40 levels deep,
/// every step that TurnsFar). f must not vanish on the grid. visit(i, f(w[i])) sees each
/// grid value once, in order, so that a caller can scan it (for Ms) in the same pass. A
/// visit that returns bool ends the scan when it returns false (a caller that has seen
/// enough); the turn is then NaN.
template <typename OnGrid, typename At, typename Visit>
double TurnAlongGrid(std::span<const double> w, const OnGrid& on_grid, const At& at,
                     const Visit& visit) {
  constexpr bool kCanEnd =
      std::is_same_v<std::invoke_result_t<const Visit&, std::size_t, std::complex<double>>, bool>;
  int crossings = 0;
  const auto subdivide = [&](const auto& self, double a, double b, std::complex<double> fa,
                             std::complex<double> fb, int depth) -> void {
    if (depth < 40 && TurnsFar(fa, fb)) {
      const double m = std::sqrt(a * b);
      const std::complex<double> fm = at(m);
      self(self, a, m, fa, fm, depth + 1);
      self(self, m, b, fm, fb, depth + 1);
      return;
    }
    crossings += CutCrossing(fa, fb);
  };
  const std::complex<double> first = on_grid(std::size_t{0});
  if constexpr (kCanEnd) {
    if (!visit(std::size_t{0}, first)) return std::nan("");
  } else {
    visit(std::size_t{0}, first);
  }
  std::complex<double> previous = first;
  for (std::size_t i = 1; i < w.size(); ++i) {
    const std::complex<double> next = on_grid(i);
    if constexpr (kCanEnd) {
      if (!visit(i, next)) return std::nan("");
    } else {
      visit(i, next);
    }
    // The common short step stays inline; only a far turn recurses.
    if (TurnsFar(previous, next)) {
      subdivide(subdivide, w[i - 1], w[i], previous, next, 0);
    } else {
      crossings += CutCrossing(previous, next);
    }
    previous = next;
  }
  return std::arg(previous) - std::arg(first) + 2.0 * std::numbers::pi * crossings;
}

template <typename OnGrid, typename At>
double TurnAlongGrid(std::span<const double> w, const OnGrid& on_grid, const At& at) {
  return TurnAlongGrid(w, on_grid, at, [](std::size_t, std::complex<double>) {});
}

/// N, the clockwise encirclements of -1 (see the math above).
/// @param loop_at_first   L at the grid's first frequency (low enough that 1 + L turns
///                        less than 180 degrees below it)
/// @param first_rad_per_s that frequency (its sign convention fixes K0's sign)
/// @param integrators     net integrators n
/// @param turn            TurnAlongGrid of 1 + L from the first frequency to W
/// @param return_difference_at_last  1 + L(j W); for a sampled loop, whose grid ends at
///                        the Nyquist frequency where the unit circle closes on itself, 1
int ClockwiseEncirclements(std::complex<double> loop_at_first, double first_rad_per_s,
                           int integrators, double turn,
                           std::complex<double> return_difference_at_last);

}  // namespace identune::analysis
