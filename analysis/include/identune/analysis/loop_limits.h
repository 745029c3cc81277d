// What a continuous loop L(s) = R(s) e^(-theta s) does beyond any frequency grid, w -> inf:
// the one definition that AnalyzeLoop (loop_analysis.h) and the tuner's screen
// (design/loop_screen.h) add to what they find on their grids.
//
//   const double l_inf = RationalPartAtInfinity(loop);       // R(inf), 0 if strictly proper
//   if (IsNeutralLoop(l_inf, loop.delay_s())) ...            // never stable
//   const double ms = MsAtInfinity(l_inf, loop.delay_s());   // sup |S| as w -> inf
//
// A strictly proper loop has L -> 0, so |S| -> 1 and |T| -> 0. A biproper one has
// R -> R(inf): without deadtime S -> 1/(1 + R(inf)); with deadtime L circles at radius
// |R(inf)| forever, so |1 + L| comes to 1 - |R(inf)| again and again, and at |R(inf)| >= 1
// the loop is a neutral delay system, with infinitely many closed-loop poles at or right of
// the imaginary axis (Hale and Verduyn Lunel, Introduction to Functional Differential
// Equations, 1993, ch. 9): never stable, whatever the finite frequencies say.
//
// The grids between the limits share one rule as well: FeatureGridSpan's span, its top
// raised by RaiseGridTop until the rest is the limit, LoopGridCount points at each grid's
// own density (LoopGrid lays them).
#pragma once

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <vector>

#include "identune/analysis/transfer_function.h"

namespace identune::analysis {

/// R(j w) = num(j w)/den(j w): g at s = j w [rad/s] with its deadtime left out.
inline std::complex<double> RationalPartAt(const TransferFunction& g, double w) {
  const std::complex<double> jw(0.0, w);
  return EvaluatePolynomial(g.num(), jw) / EvaluatePolynomial(g.den(), jw);
}

/// R(inf), signed: num[0]/den[0] of a biproper g, 0 of a strictly proper one.
inline double RationalPartAtInfinity(const TransferFunction& g) {
  return g.is_biproper() ? g.num().front() / g.den().front() : 0.0;
}

/// A loop with deadtime whose rational part tends to |R(inf)| >= 1: a neutral delay system.
inline bool IsNeutralLoop(double at_infinity, double delay_s) {
  return delay_s > 0.0 && std::abs(at_infinity) >= 1.0;
}

/// lim sup |1/(1 + L(j w))| as w -> inf: 1/(1 - |R(inf)|) with a deadtime, 1/|1 + R(inf)|
/// without (1 for a strictly proper loop). For a loop that is not neutral.
inline double MsAtInfinity(double at_infinity, double delay_s) {
  return delay_s > 0.0 ? 1.0 / (1.0 - std::abs(at_infinity)) : 1.0 / std::abs(1.0 + at_infinity);
}

/// lim sup |L/(1 + L)| as w -> inf: |R(inf)|/(1 - |R(inf)|) with a deadtime,
/// |R(inf)/(1 + R(inf))| without (0 for a strictly proper loop). For a loop that is not neutral.
inline double MtAtInfinity(double at_infinity, double delay_s) {
  const double l_inf = std::abs(at_infinity);
  return delay_s > 0.0 ? l_inf / (1.0 - l_inf) : std::abs(at_infinity / (1.0 + at_infinity));
}

/// Where a loop's frequency grid starts and first ends [rad/s]: 1e-3 of its lowest feature
/// and 1e3 of its highest, the features being the magnitudes of the roots off the origin,
/// 1/theta and `extra` (1 rad/s when there are none). Below and above, the limits take over;
/// each grid then raises its top until the rational part has settled (AnalyzeLoop for its
/// loop, the screen for every controller in its box).
struct GridSpan {
  double lo = 0.0, hi = 0.0;
};
inline GridSpan FeatureGridSpan(const std::vector<std::complex<double>>& zeros,
                                const std::vector<std::complex<double>>& poles, double delay_s,
                                std::vector<double> extra = {}) {
  std::vector<double>& features = extra;
  for (const auto* roots : {&poles, &zeros}) {
    for (const auto& r : *roots) features.push_back(std::abs(r));
  }
  if (delay_s > 0.0) features.push_back(1.0 / delay_s);
  if (features.empty()) features.push_back(1.0);
  const auto [lowest, highest] = std::minmax_element(features.begin(), features.end());
  return {*lowest * 1e-3, *highest * 1e3};
}

/// How many points a loop's logarithmic grid from lo to hi [rad/s] has at
/// `points_per_decade`: ceil(log10(hi/lo) points_per_decade) + 1, at least 2. The density
/// is each grid's own: AnalyzeLoop's 60 per decade, with points of its own around each
/// root (loop_analysis.h); the tuner's screen's 100, one grid for every controller in its
/// box and no points of its own (design/loop_screen.h lays LoopGrid's at its own density).
inline int LoopGridCount(double lo, double hi, double points_per_decade) {
  return std::max(2, static_cast<int>(std::ceil(std::log10(hi / lo) * points_per_decade)) + 1);
}

/// The loop grid: LoopGridCount(span.lo, span.hi, points_per_decade) points
/// w_i = lo (hi/lo)^(i/(count - 1)) [rad/s]. Precondition: 0 < span.lo < span.hi, finite.
inline std::vector<double> LoopGrid(GridSpan span, double points_per_decade) {
  const double lo = span.lo, hi = span.hi;
  const int count = LoopGridCount(lo, hi, points_per_decade);
  std::vector<double> w(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    w[static_cast<std::size_t>(i)] = lo * std::pow(hi / lo, static_cast<double>(i) / (count - 1));
  }
  return w;
}

/// Raises a grid's top [rad/s] by `factor` while `unsettled(top)`, at most `steps` times: how
/// each grid goes on up from FeatureGridSpan's hi until what lies beyond is the limit.
template <typename Unsettled>
double RaiseGridTop(double top, double factor, int steps, Unsettled unsettled) {
  for (int i = 0; i < steps && unsettled(top); ++i) top *= factor;
  return top;
}

}  // namespace identune::analysis
