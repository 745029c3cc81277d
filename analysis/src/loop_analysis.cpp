#include "identune/analysis/loop_analysis.h"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <numbers>

#include "identune/analysis/delay_ripple.h"
#include "identune/analysis/error.h"
#include "identune/analysis/frequency_response.h"
#include "identune/analysis/frequency_search.h"
#include "identune/analysis/loop_limits.h"
#include "identune/analysis/nyquist_winding.h"

namespace identune::analysis {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kPointsPerDecade = 60.0;
constexpr double kNegligibleLoopGain = 1e-3;
constexpr double kMaxWindingStep = kPi / 6.0;  // subdivide when 1 + L turns more than 30 deg
// A biproper loop's grid ends where its rational part is this share of 1 - |L(inf)| from
// its limit, so that |L| < 1 beyond it (with |L(inf)| >= 1: of |L(inf)| - 1, at least
// this share itself).
constexpr double kSettledShare = 1e-3;

// L(s) kept as gain, roots and deadtime, so that its phase is a sum of continuous terms.
struct Factored {
  double gain = 1.0;  // leading coefficient of num (den is monic)
  std::vector<std::complex<double>> zeros, poles;
  int origin_zeros = 0, origin_poles = 0;
  double delay_s = 0.0;
  double phase_shift = 0.0;  // multiple of 2 pi making the phase start at its w -> 0+ value
  double at_infinity = 0.0;  // the rational part's limit as w -> inf (0: strictly proper)
  OpenLoopPoles open_loop;
  const TransferFunction* tf = nullptr;
};

// arg(jw - r), continuous in w > 0 for any root off the imaginary axis.
double FactorPhase(std::complex<double> root, double w) {
  const double re = -root.real(), im = w - root.imag();
  double angle = std::atan2(im, re);
  if (re < 0.0 && angle < 0.0) angle += 2.0 * kPi;  // right-half-plane roots: branch (0, 2 pi)
  return angle;
}

double RawPhase(const Factored& f, double w) {
  double phase = f.gain < 0.0 ? kPi : 0.0;
  for (const auto& z : f.zeros) phase += FactorPhase(z, w);
  for (const auto& p : f.poles) phase -= FactorPhase(p, w);
  phase += (f.origin_zeros - f.origin_poles) * kPi / 2.0;
  return phase - w * f.delay_s;
}

Factored Factor(const TransferFunction& loop) {
  Factored f;
  f.tf = &loop;
  f.gain = loop.num().front();
  f.delay_s = loop.delay_s();
  PolynomialRoots zeros = FindRoots(loop.num()), poles = FindRoots(loop.den());
  f.open_loop = ContinuousOpenLoopPoles(zeros, poles);
  f.origin_zeros = zeros.at_origin;
  f.origin_poles = poles.at_origin;
  f.zeros = std::move(zeros.others);
  f.poles = std::move(poles.others);
  f.at_infinity = RationalPartAtInfinity(loop);
  // Expected phase at w -> 0+: -90 degrees per net integrator, and -180 more for a negative
  // low-frequency gain (the sign of the product of the remaining factors at s = 0).
  std::complex<double> low = f.gain;
  for (const auto& z : f.zeros) low *= -z;
  for (const auto& p : f.poles) low /= -p;
  const double expected =
      -(f.origin_poles - f.origin_zeros) * kPi / 2.0 - (low.real() < 0 ? kPi : 0.0);
  const double raw0 = RawPhase(f, 0.0);
  f.phase_shift = 2.0 * kPi * std::round((expected - raw0) / (2.0 * kPi));
  return f;
}

double Phase(const Factored& f, double w) { return RawPhase(f, w) + f.phase_shift; }

std::complex<double> Value(const Factored& f, double w) { return f.tf->Evaluate({0.0, w}); }

std::vector<double> Grid(const Factored& f) {
  std::vector<double> extra;
  for (const auto* roots : {&f.poles, &f.zeros}) {
    for (const auto& r : *roots) {
      const double m = std::abs(r);
      const double width = std::max(std::abs(r.real()), 1e-6 * m);
      for (const double k : {-2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0}) {
        if (m + k * width > 0) extra.push_back(m + k * width);
      }
    }
  }
  GridSpan span = FeatureGridSpan(f.zeros, f.poles, f.delay_s);
  // Far enough up that |L| has fallen well below 1 (crossovers of a high-gain loop), or,
  // biproper, that the rational part has settled at its limit.
  if (f.at_infinity != 0.0) {
    // |L(inf)| >= 1 (a neutral loop, or a plant analysed alone, ComputeUltimateGain): |L|
    // never falls below 1e-3, so the grid too ends where the rational part has settled;
    // going on up, a deadtime would turn the phase through ever more crossings (tens of
    // decades of them: the analysis never ended).
    const double l_inf = std::abs(f.at_infinity);
    const double settled = kSettledShare * (l_inf < 1.0 ? 1.0 - l_inf
                                                        : std::max(l_inf - 1.0, kSettledShare));
    span.hi = RaiseGridTop(span.hi, 10.0, 40, [&](double hi) {
      return std::abs(RationalPartAt(*f.tf, hi) - f.at_infinity) > settled;
    });
  } else {
    span.hi = RaiseGridTop(span.hi, 10.0, 40,
                           [&](double hi) { return std::abs(Value(f, hi)) > kNegligibleLoopGain; });
  }
  for (int i = 0; i < 40 && f.origin_poles == 0 && std::abs(Value(f, span.lo)) < 1.0 &&
                  std::abs(f.tf->StaticGain().value_or(0.0)) > 1.0;
       ++i) {
    span.lo /= 10.0;
  }
  std::vector<double> w = LoopGrid(span, kPointsPerDecade);
  for (const double e : extra) {
    if (e > span.lo && e < span.hi) w.push_back(e);
  }
  std::sort(w.begin(), w.end());
  w.erase(std::unique(w.begin(), w.end()), w.end());
  // Above the last frequency where |L| >= 1e-3 nothing matters: 1 + L cannot wind around
  // 0 there, and phase crossings would have gain margins above 1000 (60 dB), which are not
  // listed. With a deadtime the phase keeps turning, so cutting here saves thousands of
  // crossings. A biproper loop keeps |L| near |L(inf)|: its grid ends where the rational
  // part has settled, and what lies beyond enters as limits (see Analyze).
  if (f.at_infinity == 0.0) {
    std::size_t last = 0;
    for (std::size_t i = 0; i < w.size(); ++i) {
      if (std::abs(Value(f, w[i])) >= kNegligibleLoopGain) last = i;
    }
    w.resize(std::min(w.size(), last + 2));
  }
  return w;
}

// A loop's frequency response as the analysis needs it: continuous or sampled.
struct Response {
  std::function<std::complex<double>(double)> value;  // L at w [rad/s]
  std::function<double(double)> phase;                // arg L, continuous from w -> 0+
  OpenLoopPoles open_loop;
  // L(inf) of a biproper continuous loop's rational part (the deadtime makes its Nyquist
  // curve circle at that radius forever), 0 otherwise; L(0) of a continuous loop without
  // integrators.
  double at_infinity = 0.0;
  std::optional<double> static_gain;
  bool sampled = false;  // the grid ends at pi/Ts, where the unit circle closes
};

Response ContinuousResponse(const Factored& f) {
  Response r;
  r.value = [&f](double w) { return Value(f, w); };
  r.phase = [&f](double w) { return Phase(f, w); };
  r.open_loop = f.open_loop;
  r.at_infinity = f.at_infinity;
  if (f.open_loop.integrators() <= 0) r.static_gain = f.tf->StaticGain();
  return r;
}

struct Peak {
  double value = 0.0;
  double frequency = 0.0;
};

Peak MaximizeOnGrid(const std::vector<double>& w, const std::function<double(double)>& g) {
  std::vector<double> values(w.size());
  for (std::size_t i = 0; i < w.size(); ++i) values[i] = g(w[i]);
  Peak best{values.front(), w.front()};
  for (std::size_t i = 0; i < w.size(); ++i) {
    const bool left = i == 0 || values[i] >= values[i - 1];
    const bool right = i + 1 == w.size() || values[i] >= values[i + 1];
    if (!left || !right) continue;
    // Refined between its neighbours; a maximum at an end of the grid between it and its one
    // neighbour, where a peak can hide too (the sampled grid's last step below Nyquist).
    double at = w[i];
    if (w.size() > 1) {
      at = MaximizeFrequency(g, w[i == 0 ? 0 : i - 1], w[i + 1 == w.size() ? i : i + 1]);
    }
    const double value = std::max(g(at), values[i]);
    if (value > best.value) best = {value, value == values[i] ? w[i] : at};
  }
  return best;
}

// `best` (MaximizeOnGrid's peak of m = numerator/|1 + L|), raised to the deadtime's ripple
// tops where the grid samples the ripple too sparsely (delay_ripple.h): the envelope E
// bounds m there, so every local maximum of E on that part of the grid that exceeds the best
// so far (largest first) is refined and its ripple tops searched. Continuous loops with a
// deadtime only.
Peak WithRippleTops(Peak best, const std::vector<double>& w, const std::function<double(double)>& m,
                    const std::function<double(double)>& numerator, const Response& r,
                    double delay_s) {
  if (r.sampled || !(delay_s > 0.0) || w.size() < 3) return best;
  const std::function<double(double)> envelope = [&](double x) {
    return RippleEnvelope(numerator(x), std::abs(r.value(x)));
  };
  std::vector<double> e(w.size(), -1.0);
  for (std::size_t i = 1; i + 1 < w.size(); ++i) {
    if (RippleUnresolved(w[i - 1], w[i + 1], delay_s)) e[i] = envelope(w[i]);
  }
  std::vector<std::pair<double, std::size_t>> seeds;
  for (std::size_t i = 1; i + 1 < w.size(); ++i) {
    if (e[i] > best.value && e[i] >= e[i - 1] && e[i] >= e[i + 1]) seeds.emplace_back(e[i], i);
  }
  std::sort(seeds.begin(), seeds.end(), std::greater<>());
  for (const auto& [bound, i] : seeds) {
    if (!(bound > best.value)) break;
    const double w_star =
        std::isfinite(bound) ? MaximizeFrequency(envelope, w[i - 1], w[i + 1]) : w[i];
    const RipplePeak top = RippleTop(m, envelope, r.value, w_star, delay_s, best.value, 1e-14);
    if (top.value > best.value) best = {top.value, top.frequency_rad_per_s};
  }
  return best;
}

double Wrap180(double degrees) {
  double wrapped = std::fmod(degrees + 180.0, 360.0);
  if (wrapped <= 0.0) wrapped += 360.0;
  return wrapped - 180.0;
}

Margins ComputeMargins(const Response& f, const std::vector<double>& w) {
  Margins m;
  // Gain crossings: |L| = 1.
  auto above_one = [&](double x) { return std::abs(f.value(x)) >= 1.0; };
  for (std::size_t i = 0; i + 1 < w.size(); ++i) {
    if (above_one(w[i]) == above_one(w[i + 1])) continue;
    const double wc = BisectFrequency(above_one, w[i], w[i + 1]);
    const double phase_deg = f.phase(wc) * 180.0 / kPi;
    GainCrossing c;
    c.frequency_rad_per_s = wc;
    c.phase_margin_deg = Wrap180(180.0 + phase_deg);
    const double positive =
        c.phase_margin_deg < 0.0 ? c.phase_margin_deg + 360.0 : c.phase_margin_deg;
    c.delay_margin_s = positive * kPi / 180.0 / wc;
    m.gain_crossings.push_back(c);
  }
  // Phase crossings: arg L = -180 + 360 k. Class = floor((phase + pi)/(2 pi)).
  auto level_class = [&](double x) { return std::floor((f.phase(x) + kPi) / (2.0 * kPi)); };
  for (std::size_t i = 0; i + 1 < w.size(); ++i) {
    const double ca = level_class(w[i]), cb = level_class(w[i + 1]);
    if (ca == cb) continue;
    // Every level between the two classes is crossed (the phase moves little per step).
    for (double k = std::min(ca, cb) + 1.0; k <= std::max(ca, cb); k += 1.0) {
      auto above = [&](double x) { return (f.phase(x) + kPi) / (2.0 * kPi) >= k; };
      const double wp = BisectFrequency(above, w[i], w[i + 1]);
      const double gain_margin = 1.0 / std::abs(f.value(wp));
      if (gain_margin <= kLargestListedGainMargin) m.phase_crossings.push_back({wp, gain_margin});
    }
  }
  // Several levels crossed in one grid step come out in level order: sort by frequency.
  std::sort(m.phase_crossings.begin(), m.phase_crossings.end(),
            [](const PhaseCrossing& a, const PhaseCrossing& b) {
              return a.frequency_rad_per_s < b.frequency_rad_per_s;
            });
  for (const auto& c : m.phase_crossings) {
    if (!m.gain_margin || std::abs(std::log(c.gain_margin)) < std::abs(std::log(*m.gain_margin))) {
      m.gain_margin = c.gain_margin;
      m.phase_crossover_rad_per_s = c.frequency_rad_per_s;
    }
  }
  if (m.gain_margin) m.gain_margin_db = 20.0 * std::log10(*m.gain_margin);
  for (const auto& c : m.gain_crossings) {
    if (!m.phase_margin_deg || std::abs(c.phase_margin_deg) < std::abs(*m.phase_margin_deg)) {
      m.phase_margin_deg = c.phase_margin_deg;
      m.gain_crossover_rad_per_s = c.frequency_rad_per_s;
    }
    if (!m.delay_margin_s || c.delay_margin_s < *m.delay_margin_s) {
      m.delay_margin_s = c.delay_margin_s;
    }
  }
  return m;
}

NyquistVerdict Nyquist(const Response& f, const std::vector<double>& w) {
  NyquistVerdict v;
  v.open_loop_rhp_poles = f.open_loop.unstable;
  const auto at = [&f](double x) { return 1.0 + f.value(x); };
  const double turn = TurnAlongGrid(
      w, [&](std::size_t i) { return at(w[i]); }, at);
  v.encirclements =
      ClockwiseEncirclements(f.value(w.front()), w.front(), f.open_loop.integrators(), turn,
                             f.sampled ? std::complex<double>(1.0) : at(w.back()));
  v.closed_loop_rhp_poles = v.open_loop_rhp_poles + v.encirclements;
  v.stable = v.closed_loop_rhp_poles == 0;
  return v;
}

}  // namespace

double ContinuousPhase(const TransferFunction& loop, double frequency_rad_per_s) {
  return Phase(Factor(loop), frequency_rad_per_s);
}

namespace {

// g(s) ~ coefficient s^-integrators as s -> 0 (integrators < 0 for zeros at the origin).
struct LowFrequencyTerm {
  int integrators = 0;
  double coefficient = 0.0;
};
LowFrequencyTerm LowFrequencyTermOf(const TransferFunction& g) {
  const auto lowest = [](const std::vector<double>& p, int* at_origin) {
    std::size_t k = p.size() - 1;
    while (k > 0 && p[k] == 0.0) --k;
    *at_origin = static_cast<int>(p.size() - 1 - k);
    return p[k];
  };
  int zeros = 0, poles = 0;
  const double num = lowest(g.num(), &zeros), den = lowest(g.den(), &poles);
  return {poles - zeros, num / den};
}

// The controller for Mks: C on the analysis's frequencies and, continuous, its limits.
struct Controller {
  std::function<std::complex<double>(double)> value;
  double at_infinity = 0.0;              // C's rational part at w -> inf (signed)
  LowFrequencyTerm low, loop_low;        // C's and L's terms at w -> 0+
  std::optional<double> sampled_at_one;  // sampled: lim |C S| as z -> 1, where known
};

LoopAnalysis Analyze(const Response& r, const std::vector<double>& w, const Controller* controller,
                     double delay_s) {
  LoopAnalysis a;
  a.margins = ComputeMargins(r, w);
  const std::function<double(double)> sensitivity = [&](double x) {
    return 1.0 / std::abs(1.0 + r.value(x));
  };
  const std::function<double(double)> complementary = [&](double x) {
    const std::complex<double> L = r.value(x);
    return std::abs(L / (1.0 + L));
  };
  const Peak s = WithRippleTops(
      MaximizeOnGrid(w, sensitivity), w, sensitivity, [](double) { return 1.0; }, r, delay_s);
  const Peak t = WithRippleTops(
      MaximizeOnGrid(w, complementary), w, complementary,
      [&](double x) { return std::abs(r.value(x)); }, r, delay_s);
  a.peaks.Ms = s.value;
  a.peaks.Ms_frequency_rad_per_s = s.frequency;
  a.peaks.Mt = t.value;
  a.peaks.Mt_frequency_rad_per_s = t.frequency;
  // With integrators |L| -> inf as w -> 0+ (z -> 1), so |T| -> 1 (and |S| -> 0) there.
  if (r.open_loop.integrators() > 0 && 1.0 > a.peaks.Mt) {
    a.peaks.Mt = 1.0;
    a.peaks.Mt_frequency_rad_per_s = 0.0;
  }
  if (!r.sampled) {
    // The suprema over w include the limits w -> inf beyond the grid: |S| -> 1 for a
    // strictly proper loop; with a biproper one, L -> L(inf) e^(-j w theta), whose circle
    // comes to 1 - |L(inf)| of -1 again and again when there is a deadtime.
    // Below the grid, w -> 0+: |S(0)| = 1/|1 + L(0)| for a loop without integrators.
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const double signed_limit = r.at_infinity;
    const double l_inf = std::abs(signed_limit);
    const double ms_limit = MsAtInfinity(signed_limit, delay_s);
    const double mt_limit = MtAtInfinity(signed_limit, delay_s);
    if (ms_limit > a.peaks.Ms) {
      a.peaks.Ms = ms_limit;
      a.peaks.Ms_frequency_rad_per_s = kInf;
    }
    if (l_inf > 0.0 && mt_limit > a.peaks.Mt) {
      a.peaks.Mt = mt_limit;
      a.peaks.Mt_frequency_rad_per_s = kInf;
    }
    if (r.static_gain) {
      const double ms0 = 1.0 / std::abs(1.0 + *r.static_gain);
      const double mt0 = std::abs(*r.static_gain / (1.0 + *r.static_gain));
      if (ms0 > a.peaks.Ms) {
        a.peaks.Ms = ms0;
        a.peaks.Ms_frequency_rad_per_s = 0.0;
      }
      if (mt0 > a.peaks.Mt) {
        a.peaks.Mt = mt0;
        a.peaks.Mt_frequency_rad_per_s = 0.0;
      }
    }
    // Endless phase crossings of a biproper delayed loop: their gain margins tend to
    // 1/|L(inf)|, which is then the headline if it is closest to 1.
    if (l_inf > 0.0 && delay_s > 0.0) {
      const double limit = 1.0 / l_inf;
      Margins& m = a.margins;
      if (!m.gain_margin || std::abs(std::log(limit)) < std::abs(std::log(*m.gain_margin))) {
        m.gain_margin = limit;
        m.gain_margin_db = 20.0 * std::log10(limit);
        m.phase_crossover_rad_per_s = kInf;
      }
    }
  }
  if (controller != nullptr) {
    const std::function<double(double)> noise = [&](double x) {
      return std::abs(controller->value(x) / (1.0 + r.value(x)));
    };
    const Peak ks = WithRippleTops(
        MaximizeOnGrid(w, noise), w, noise,
        [&](double x) { return std::abs(controller->value(x)); }, r, delay_s);
    a.peaks.Mks = ks.value;
    a.peaks.Mks_frequency_rad_per_s = ks.frequency;
    if (controller->sampled_at_one && *controller->sampled_at_one > *a.peaks.Mks) {
      a.peaks.Mks = *controller->sampled_at_one;
      a.peaks.Mks_frequency_rad_per_s = 0.0;
    }
    if (!r.sampled) {
      // w -> inf: |C(inf)| times |S|'s limit. w -> 0+: C S ~ (c0 s^-m)/(1 + l0 s^-n), which
      // is c0/(1 + l0) for m = n = 0, c0/l0 for m = n > 0 and 0 for n > m.
      const double at_infinity =
          std::abs(controller->at_infinity) * MsAtInfinity(r.at_infinity, delay_s);
      if (at_infinity > *a.peaks.Mks) {
        a.peaks.Mks = at_infinity;
        a.peaks.Mks_frequency_rad_per_s = std::numeric_limits<double>::infinity();
      }
      const LowFrequencyTerm& c = controller->low;
      const LowFrequencyTerm& l = controller->loop_low;
      if (c.integrators == l.integrators && c.integrators >= 0) {
        const double at_zero =
            std::abs(c.coefficient / (c.integrators == 0 ? 1.0 + l.coefficient : l.coefficient));
        if (at_zero > *a.peaks.Mks) {
          a.peaks.Mks = at_zero;
          a.peaks.Mks_frequency_rad_per_s = 0.0;
        }
      }
    }
  }
  a.nyquist = Nyquist(r, w);
  return a;
}

LoopAnalysis NeutralLoop(const Factored& f) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  LoopAnalysis a;
  a.nyquist.neutral = true;
  a.nyquist.stable = false;
  a.nyquist.open_loop_rhp_poles = f.open_loop.unstable;
  a.nyquist.closed_loop_rhp_poles = -1;
  a.peaks.Ms = a.peaks.Mt = kInf;
  a.peaks.Ms_frequency_rad_per_s = a.peaks.Mt_frequency_rad_per_s = kInf;
  return a;
}

}  // namespace

LoopAnalysis AnalyzeLoop(const TransferFunction& loop,
                         const std::optional<TransferFunction>& controller) {
  const Factored f = Factor(loop);
  if (IsNeutralLoop(f.at_infinity, f.delay_s)) return NeutralLoop(f);
  if (!controller) return Analyze(ContinuousResponse(f), Grid(f), nullptr, loop.delay_s());
  const Controller c{[&controller](double x) {
                       return controller->Evaluate({0.0, x});
                     },
                     RationalPartAtInfinity(*controller), LowFrequencyTermOf(*controller),
                     LowFrequencyTermOf(loop)};
  return Analyze(ContinuousResponse(f), Grid(f), &c, loop.delay_s());
}

namespace {

std::complex<double> FilterAt(const DiscreteFilter& filter, std::complex<double> z_inverse) {
  std::complex<double> num = 0.0, den = 0.0, power = 1.0;
  for (std::size_t k = 0; k < std::max(filter.num.size(), filter.den.size()); ++k) {
    if (k < filter.num.size()) num += filter.num[k] * power;
    if (k < filter.den.size()) den += filter.den[k] * power;
    power *= z_inverse;
  }
  return num / den;
}

// Multiplicity of z = 1 as a root of p(z^-1), and the roots of z^m p(z^-1) elsewhere.
int RootsAtOne(std::vector<double> p, std::vector<std::complex<double>>* others) {
  while (p.size() > 1 && p.back() == 0.0) p.pop_back();
  int count = 0;
  double scale = 0.0;
  for (const double c : p) scale = std::max(scale, std::abs(c));
  while (p.size() > 1) {
    double at_one = 0.0;
    for (const double c : p) at_one += c;
    if (std::abs(at_one) > 1e-12 * scale) break;
    // Divide by (1 - z^-1): q_k = sum_{i<=k} p_i.
    std::vector<double> q(p.size() - 1);
    double running = 0.0;
    for (std::size_t k = 0; k + 1 < p.size(); ++k) q[k] = running += p[k];
    p = std::move(q);
    ++count;
  }
  if (others != nullptr && p.size() > 1) {
    // z^m p(z^-1) = p0 z^m + p1 z^(m-1) + ...: already descending powers of z.
    *others = TransferFunction({1.0}, p).Poles();
  }
  return count;
}

}  // namespace

namespace {

// The slowest frequency [rad/s] that a root z of the sampled loop stands for, |ln z|/Ts: of
// the plant's state matrix and the controller's numerator and denominator. Roots at z = 1
// (integrators, counted apart) and at z = 0 (pure delays) are none; +inf when no root is.
double SlowestSampledFeature(const SampledPlant& plant, const DiscreteFilter& controller) {
  const double Ts = plant.Ts();
  double slowest = std::numeric_limits<double>::infinity();
  const auto add = [&](std::complex<double> z) {
    const double w = std::abs(std::log(z)) / Ts;
    if (std::isfinite(w) && w > 1e-12 * kPi / Ts) slowest = std::min(slowest, w);
  };
  if (plant.state_dimension() > 0) {
    const Eigen::EigenSolver<Eigen::MatrixXd> eigen(plant.Phi(), /*computeEigenvectors=*/false);
    for (Eigen::Index i = 0; i < eigen.eigenvalues().size(); ++i) add(eigen.eigenvalues()(i));
  }
  for (const auto* polynomial : {&controller.num, &controller.den}) {
    for (const auto& z : FindRoots(*polynomial).others) add(z);
  }
  return slowest;
}

}  // namespace

LoopAnalysis AnalyzeSampledLoop(const SampledPlant& plant, const DiscreteFilter& controller) {
  if (controller.num.empty() || controller.den.empty() || controller.den.front() == 0.0) {
    throw InvalidInput("discrete controller needs coefficients and den[0] != 0");
  }
  for (const double c : controller.num) {
    if (!std::isfinite(c)) throw InvalidInput("discrete controller coefficient is not finite");
  }
  for (const double c : controller.den) {
    if (!std::isfinite(c)) throw InvalidInput("discrete controller coefficient is not finite");
  }
  const double Ts = plant.Ts();
  Response r;
  r.sampled = true;
  r.open_loop = SampledOpenLoopPoles(plant);
  std::vector<std::complex<double>> controller_poles;
  const int controller_integrators = RootsAtOne(controller.den, &controller_poles);
  const bool controller_poles_at_one_free = controller_integrators == 0;
  r.open_loop.origin_poles += controller_integrators;
  r.open_loop.origin_zeros += RootsAtOne(controller.num, nullptr);
  for (const auto& p : controller_poles) {
    r.open_loop.unstable += std::abs(p) > 1.0 + 1e-12 ? 1 : 0;
  }
  auto value = [&plant, &controller, Ts](double w) {
    const std::complex<double> z = std::polar(1.0, w * Ts);
    return FilterAt(controller, 1.0 / z) * plant.Evaluate(z);
  };
  r.value = value;

  // Grid from 1e-5 of the Nyquist frequency, or lower, to 1e-3 of the loop's slowest
  // feature (as the continuous grid reaches; a fast-sampled servo's peaks can lie decades
  // below 1e-5 of Nyquist), up to Nyquist, refined until arg L turns < 30 degrees.
  const double w_high = kPi / Ts;
  const double w_low = std::min(1e-5 * w_high, 1e-3 * SlowestSampledFeature(plant, controller));
  std::vector<double> w = LogSpace(w_low, w_high, static_cast<int>(5 * kPointsPerDecade) + 1);
  auto turn = [](std::complex<double> a, std::complex<double> b) { return std::arg(b / a); };
  for (int pass = 0; pass < 20; ++pass) {
    std::vector<double> refined = {w.front()};
    bool changed = false;
    for (std::size_t i = 1; i < w.size(); ++i) {
      if (std::abs(turn(value(w[i - 1]), value(w[i]))) > kMaxWindingStep) {
        refined.push_back(0.5 * (w[i - 1] + w[i]));
        changed = true;
      }
      refined.push_back(w[i]);
    }
    w = std::move(refined);
    if (!changed) break;
  }
  // Unwrapped phase table, starting at -90 degrees per integrator (-180 more for a negative
  // low-frequency gain: L ~ K0/(j w Ts)^n near z = 1).
  std::vector<double> table(w.size());
  const std::complex<double> first = value(w.front());
  const double low_sign =
      (first * std::pow(std::complex<double>(0.0, w.front() * Ts), r.open_loop.integrators()))
          .real();
  const double expected = -r.open_loop.integrators() * kPi / 2.0 - (low_sign < 0.0 ? kPi : 0.0);
  table[0] = std::arg(first) + 2.0 * kPi * std::round((expected - std::arg(first)) / (2.0 * kPi));
  for (std::size_t i = 1; i < w.size(); ++i) {
    table[i] = table[i - 1] + turn(value(w[i - 1]), value(w[i]));
  }
  r.phase = [w, table, value, turn](double x) {
    auto it = std::upper_bound(w.begin(), w.end(), x);
    const std::size_t i = it == w.begin() ? 0 : static_cast<std::size_t>(it - w.begin()) - 1;
    return table[i] + turn(value(w[i]), value(x));
  };
  // The grid ends at pi/Ts, where the unit circle closes: no limits beyond it. Below it,
  // z -> 1 with integral action in C: C S -> 1/G(1), the plant's static gain (0 when it
  // integrates too).
  Controller c{
      [&controller, Ts](double x) { return FilterAt(controller, std::polar(1.0, -x * Ts)); },
      0.0,
      {},
      {},
      std::nullopt};
  if (!controller_poles_at_one_free) {
    c.sampled_at_one = SampledOpenLoopPoles(plant).origin_poles > 0
                           ? 0.0
                           : 1.0 / std::abs(plant.Evaluate(std::complex<double>(1.0, 0.0)));
  }
  return Analyze(r, w, &c, 0.0);
}

namespace {

// One point of the curves: L and its (already continuous) phase [rad].
void AddCurvePoint(LoopCurves& c, std::complex<double> L, double phase) {
  c.nyquist_real.push_back(L.real());
  c.nyquist_imag.push_back(L.imag());
  c.loop_magnitude_db.push_back(20.0 * std::log10(std::abs(L)));
  c.loop_phase_deg.push_back(phase * 180.0 / kPi);
  c.sensitivity_db.push_back(-20.0 * std::log10(std::abs(1.0 + L)));
  c.complementary_sensitivity_db.push_back(20.0 * std::log10(std::abs(L / (1.0 + L))));
}

}  // namespace

LoopCurves ComputeLoopCurves(const TransferFunction& loop, int points) {
  if (points < 2) throw InvalidInput(fmt::format("{} curve points are fewer than 2", points));
  const Factored f = Factor(loop);
  const std::vector<double> range = Grid(f);
  LoopCurves c;
  c.frequency_rad_per_s = LogSpace(range.front(), range.back(), points);
  for (const double w : c.frequency_rad_per_s) AddCurvePoint(c, Value(f, w), Phase(f, w));
  return c;
}

LoopCurves ComputeSampledLoopCurves(const SampledPlant& plant, const DiscreteFilter& controller,
                                    int points) {
  if (points < 2) throw InvalidInput(fmt::format("{} curve points are fewer than 2", points));
  if (controller.num.empty() || controller.den.empty() || controller.den.front() == 0.0) {
    throw InvalidInput("discrete controller needs coefficients and den[0] != 0");
  }
  const double Ts = plant.Ts(), w_high = kPi / Ts;
  LoopCurves c;
  c.frequency_rad_per_s = LogSpace(1e-4 * w_high, w_high, points);
  std::complex<double> previous;
  double phase = 0.0;
  for (std::size_t i = 0; i < c.frequency_rad_per_s.size(); ++i) {
    const std::complex<double> z = std::polar(1.0, c.frequency_rad_per_s[i] * Ts);
    const std::complex<double> L = FilterAt(controller, 1.0 / z) * plant.Evaluate(z);
    phase = i == 0 ? std::arg(L) : phase + std::arg(L / previous);
    previous = L;
    AddCurvePoint(c, L, phase);
  }
  return c;
}

UltimateGain ComputeUltimateGain(const TransferFunction& plant) {
  const Factored f = Factor(plant);
  const Margins m = ComputeMargins(ContinuousResponse(f), Grid(f));
  UltimateGain u;
  if (m.phase_crossings.empty()) return u;
  const PhaseCrossing& first = m.phase_crossings.front();
  u.w180_rad_per_s = first.frequency_rad_per_s;
  u.Ku = first.gain_margin;
  u.Tu_s = 2.0 * kPi / first.frequency_rad_per_s;
  return u;
}

}  // namespace identune::analysis
