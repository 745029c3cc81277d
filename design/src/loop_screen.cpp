#include "identune/design/loop_screen.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <numbers>

#include "identune/analysis/delay_ripple.h"
#include "identune/analysis/error.h"
#include "identune/analysis/frequency_response.h"
#include "identune/analysis/frequency_search.h"
#include "identune/analysis/loop_limits.h"
#include "identune/analysis/nyquist_winding.h"
#include "identune/design/refined_pid.h"
#include "pid_response.h"

namespace identune::design {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kPointsPerDecade = 100.0;
constexpr double kNegligibleLoopGain = 1e-3;
constexpr double kRefineLogTolerance = 1e-9;
// Mt's and Mks's refinement: a peak's value is flat in ln w to second order, so 1e-7 in
// ln w leaves it within ~1e-14 relative, in fewer golden-section steps than 1e-9.
constexpr double kPeakLogTolerance = 1e-7;

// The largest value on the grid (ends included) and the interior local maxima that could
// hold the supremum: the two largest, and the two whose grid value plus their relief (how
// far the higher neighbour lies below them) is largest, since a deadtime ripple a few grid
// steps wide can have its top between points (as Check's dips for Ms). Each with its
// ceiling, the value plus its rise over the lower neighbour: a parabolic peak between grid
// points exceeds its grid value by at most a quarter of that rise.
struct GridPeaks {
  double largest = 0.0;
  std::array<std::size_t, 4> at = {0, 0, 0, 0};  // 0: none (an end is no interior maximum)
  std::array<double, 4> score = {-1.0, -1.0, -1.0, -1.0};
  std::array<double, 4> ceiling = {0.0, 0.0, 0.0, 0.0};
  double before = -1.0, previous = -1.0;  // the last two values visited
  std::size_t visited = 0;                // how many (the scan may end early)

  void Keep(std::size_t first, std::size_t i, double value, double top) {
    if (value > score[first]) {
      at[first + 1] = at[first];
      score[first + 1] = score[first];
      ceiling[first + 1] = ceiling[first];
      at[first] = i;
      score[first] = value;
      ceiling[first] = top;
    } else if (value > score[first + 1]) {
      at[first + 1] = i;
      score[first + 1] = value;
      ceiling[first + 1] = top;
    }
  }
  void Visit(std::size_t i, double value) {
    largest = std::max(largest, value);
    if (i > 1 && previous >= before && previous >= value) {
      const double top = previous + (previous - std::min(before, value));
      Keep(0, i - 1, previous, top);
      Keep(2, i - 1, previous + (previous - std::max(before, value)), top);
    }
    before = previous;
    previous = value;
    visited = i + 1;
  }
};

}  // namespace

LoopScreen::LoopScreen(const analysis::TransferFunction& plant, Loop loop, const Range& range,
                       double N, double Ts)
    : LoopScreen(plant, loop, range, Form{0, N, false, 0.0, false, false}, Ts) {}

LoopScreen::LoopScreen(const analysis::TransferFunction& plant, Loop loop, const Range& range,
                       const Form& form, double Ts)
    : plant_(plant), sampled_(plant, Ts), loop_(loop), form_(form), Ts_(Ts) {
  const double N = form.N;
  if (!(range.kp_max > 0.0 && range.ti_max > 0.0 && range.td_max >= 0.0) ||
      !std::isfinite(range.kp_max) || !std::isfinite(range.ti_max) ||
      !std::isfinite(range.td_max)) {
    throw InvalidInput("screen range needs finite kp_max > 0, ti_max > 0, td_max >= 0");
  }
  if (form.filter_order < 0 || form.filter_order > 2) {
    throw InvalidInput(fmt::format("filter order {} is not 0, 1 or 2", form.filter_order));
  }
  if (form.filter_order == 0 && (!std::isfinite(N) || N <= 0.0)) {
    throw InvalidInput(fmt::format("N {} is not positive", N));
  }
  if (form.tune_N && form.filter_order != 0) {
    throw InvalidInput("a tuned N needs filter order 0 (N does not act with a measurement filter)");
  }
  if (form.filter_order != 0 && !(form.tf_min > 0.0 && std::isfinite(form.tf_min))) {
    throw InvalidInput(fmt::format("tf_min {} s is not positive", form.tf_min));
  }
  // Open-loop poles (the plant's and the controller's integrator) and the features that
  // set the grid.
  const analysis::PolynomialRoots zeros = analysis::FindRoots(plant.num());
  const analysis::PolynomialRoots poles = analysis::FindRoots(plant.den());
  analysis::GridSpan span =
      analysis::FeatureGridSpan(zeros.others, poles.others, plant.delay_s(), {1.0 / range.ti_max});
  open_loop_ = loop == Loop::kContinuous ? analysis::ContinuousOpenLoopPoles(zeros, poles)
                                         : analysis::SampledOpenLoopPoles(sampled_);
  ++open_loop_.origin_poles;  // the controller's integrator
  if (loop == Loop::kContinuous) plant_at_infinity_ = analysis::RationalPartAtInfinity(plant);
  if (const auto K = plant.StaticGain()) {
    control_at_zero_ = *K != 0.0 ? 1.0 / std::abs(*K) : 0.0;
  }
  if (loop == Loop::kSampled) {
    span.hi = kPi / Ts;
  } else {
    // Up to where |L| < 1e-3 for every screened controller, or, for a biproper plant,
    // where |L| is within 1e-3 of its limit |C(inf) G(inf)| (see Check).
    const double loop_gain_max =
        range.kp_max * (1.0 + (form.filter_order == 0 ? N : range.td_max / form.tf_min));
    const double limit = analysis::RationalPartAtInfinity(plant);
    if (form.filter_order != 0) span.hi = std::max(span.hi, 10.0 / form.tf_min);
    span.hi = analysis::RaiseGridTop(span.hi, 3.0, 60, [&](double hi) {
      return loop_gain_max * std::abs(analysis::RationalPartAt(plant, hi) - limit) >=
             kNegligibleLoopGain;
    });
  }
  if (!(span.hi > span.lo)) {
    throw InvalidInput("the plant's features lie above the Nyquist frequency");
  }
  // The loop grid (analysis/loop_limits.h) at the screen's density, the plant evaluated on
  // it once below; the sampled loop's grid ends exactly at the Nyquist frequency (z = -1),
  // which lo (hi/lo)^1 may miss by a rounding.
  w_ = analysis::LoopGrid(span, kPointsPerDecade);
  if (loop == Loop::kSampled) w_.back() = kPi / Ts;
  if (loop == Loop::kContinuous && plant.delay_s() > 0.0) {
    ripple_unresolved_.assign(w_.size(), 0);
    for (std::size_t i = 1; i + 1 < w_.size(); ++i) {
      ripple_unresolved_[i] = analysis::RippleUnresolved(w_[i - 1], w_[i + 1], plant.delay_s());
    }
  }
  for (const double w : w_) {
    plant_on_grid_.push_back(PlantAt(w));
    const double g = std::norm(plant_on_grid_.back());
    inverse_plant_norm_.push_back(g > 0.0 ? 1.0 / g : HUGE_VAL);
    if (loop == Loop::kSampled) {
      const std::complex<double> q = std::polar(1.0, -w * Ts);
      z_inverse_.push_back(q);
      integral_factor_.push_back(q / (1.0 - q));
      derivative_factor_.push_back(1.0 - q);
    }
  }
}

std::complex<double> LoopScreen::PlantAt(double w) const {
  return loop_ == Loop::kSampled ? sampled_.Evaluate(std::polar(1.0, w * Ts_))
                                 : plant_.Evaluate({0.0, w});
}

PidCoefficients LoopScreen::SampledCoefficients(double Kp, double Ti, double Td, double N,
                                                double Tf) const {
  const PidGains gains(Kp, Ti, Td, 1.0, form_.filter_order == 0 ? N : 1.0);
  return Discretize(form_.filter_order == 0 ? gains : gains.WithFilter({form_.filter_order, Tf}),
                    Ts_);
}

std::complex<double> LoopScreen::ControllerAt(double Kp, double Ti, double Td, double N, double Tf,
                                              double w) const {
  if (loop_ == Loop::kContinuous) {
    return form_.filter_order == 0 ? detail::ContinuousPidAt(Kp, Ti, Td, N, w)
                                   : detail::FilteredPidAt(Kp, Ti, Td, form_.filter_order, Tf, w);
  }
  return detail::SampledFeedbackAt(SampledCoefficients(Kp, Ti, Td, N, Tf),
                                   std::polar(1.0, -w * Ts_));
}

LoopScreen::Verdict LoopScreen::Check(double Kp, double Ti, double Td, double filter,
                                      const Limits* stop) const {
  // This controller's N (fixed or its own) and measurement filter.
  const double N = form_.tune_N ? filter : form_.N;
  const double Tf = form_.filter_order == 0 ? 0.0 : filter;
  // The sampled controller's coefficients do not change along the grid: compute once.
  PidCoefficients c;
  if (loop_ == Loop::kSampled) c = SampledCoefficients(Kp, Ti, Td, N, Tf);
  const int order = form_.filter_order;
  const auto controller = [&](std::size_t i) {
    if (loop_ == Loop::kContinuous) {
      return order == 0 ? detail::ContinuousPidAt(Kp, Ti, Td, N, w_[i])
                        : detail::FilteredPidAt(Kp, Ti, Td, order, Tf, w_[i]);
    }
    const std::complex<double> pid =
        detail::SampledPid(c, integral_factor_[i], derivative_factor_[i], z_inverse_[i]);
    return order == 0 ? pid : pid * detail::SampledFilterAt(c, z_inverse_[i]);
  };
  const auto return_difference = [&](std::size_t i) {
    return 1.0 + controller(i) * plant_on_grid_[i];
  };
  const auto at = [&](double w) { return 1.0 + ControllerAt(Kp, Ti, Td, N, Tf, w) * PlantAt(w); };

  // A biproper plant with deadtime: L tends to C(inf) G(inf) e^(-j w theta), a circle of
  // that radius. At or above 1 the loop is a neutral delay system (never stable); below,
  // Ms includes the circle's closest approach to -1 (analysis/loop_limits.h, the test
  // AnalyzeLoop makes).
  // C(inf): Kp (1 + N) with a derivative, Kp without; Kp Td/Tf through a first-order
  // filter, 0 through a second-order one.
  const double controller_at_infinity =
      order == 0 ? Kp * (Td > 0.0 ? 1.0 + N : 1.0) : (order == 1 ? Kp * Td / Tf : 0.0);
  const double loop_at_infinity = plant_at_infinity_ * controller_at_infinity;
  const double delay_s = plant_.delay_s();
  if (analysis::IsNeutralLoop(loop_at_infinity, delay_s)) return {};
  // Beyond the grid |L - L(inf)| < 1e-3 only, so within 1e-3 below 1 the circle may still
  // wind around -1 out there: the grid cannot certify the loop, which is not a neutral one
  // but has Ms >= 1/(1 - |L(inf)|) >= 1000. AnalyzeLoop settles it on a grid that ends
  // within 1e-3 of the gap 1 - |L(inf)|, at a cost without bound as the gap closes.
  if (delay_s > 0.0 && std::abs(loop_at_infinity) >= 1.0 - kNegligibleLoopGain) {
    return {false, analysis::MsAtInfinity(loop_at_infinity, delay_s), HUGE_VAL, HUGE_VAL, HUGE_VAL};
  }

  // Winding of 1 + L along the grid, scanning |1 + L|^2 in the same pass for its two lowest
  // local minima, and for the two whose dip could hide the lowest value: a minimum's grid
  // value less its relief (how far its higher neighbour rises above it). A deadtime ripple
  // only a few grid steps wide can have its bottom between points, its grid value above
  // another minimum's while it is the deeper (a delayed biproper plant sampled fast:
  // Ms 1.39999 on the grid points, 1.40020 in fact).
  const std::size_t n = w_.size();
  double best_norm = HUGE_VAL, second_norm = HUGE_VAL;
  std::size_t best = 0, second = n;
  std::array<double, 2> bound = {HUGE_VAL, HUGE_VAL};
  std::array<std::size_t, 2> bounded = {n, n};
  double norm_before = HUGE_VAL, norm_previous = HUGE_VAL;
  std::complex<double> last;
  GridPeaks t_peaks, ks_peaks;  // of |T|^2 and |C S|^2, when the form asks
  // With `stop`, a grid value beyond a limit settles the verdict (the supremum is at least
  // the grid's value): the scan ends there, unsettled (see Check's contract).
  const double ms_end = stop != nullptr ? 1.0 / (stop->ms * stop->ms) : 0.0;
  const double mt_end = stop != nullptr ? stop->mt * stop->mt : HUGE_VAL;
  const double mks_end = stop != nullptr ? stop->mks * stop->mks : HUGE_VAL;
  Verdict ended;  // the scan's verdict where a limit ended it
  // The ripple envelopes' largest values where the grid cannot resolve the deadtime's
  // ripple (analysis/delay_ripple.h): 1/(1 - |L|), |L|/(1 - |L|), |C|/(1 - |L|). The first
  // two grow with |L|: the scan keeps the largest |L|^2 and its point, the third's square
  // (|C|^2 = |C S|^2 |1 + L|^2).
  double loop_norm_max = -1.0, ks_envelope_max = -1.0;
  std::size_t loop_norm_at = 0, ks_envelope_at = 0;
  const bool ripples = !ripple_unresolved_.empty();
  const auto visit = [&](std::size_t i, std::complex<double> v) {
    const double norm = std::norm(v);
    if (norm < ms_end) {
      ended.Ms = 1.0 / std::sqrt(norm);
      return false;
    }
    const bool unresolved = ripples && ripple_unresolved_[i] != 0;
    // |L|^2, once for the peaks and envelopes that need it (not for Ms alone).
    const double loop_norm = form_.mt || form_.mks || unresolved ? std::norm(v - 1.0) : 0.0;
    if (unresolved) {
      if (loop_norm > loop_norm_max) {
        loop_norm_max = loop_norm;
        loop_norm_at = i;
      }
    }
    if (form_.mt) {
      const double t = loop_norm / norm;
      if (t > mt_end) {
        ended.Mt = std::sqrt(t);
        return false;
      }
      t_peaks.Visit(i, t);
    }
    // |C S|^2 = |T|^2 / |G|^2 (1/|G|^2 kept per grid point): no second C(j w).
    if (form_.mks) {
      const double ks = inverse_plant_norm_[i] < HUGE_VAL
                            ? loop_norm / norm * inverse_plant_norm_[i]
                            : std::norm(controller(i)) / norm;
      if (ks > mks_end) {
        ended.Mks = std::sqrt(ks);
        return false;
      }
      ks_peaks.Visit(i, ks);
      if (unresolved) {
        const double over = 1.0 - std::sqrt(loop_norm);
        const double e = over > 0.0 ? ks * norm / (over * over) : HUGE_VAL;
        if (e > ks_envelope_max) {
          ks_envelope_max = e;
          ks_envelope_at = i;
        }
      }
    }
    if (i == 0) best_norm = norm;
    if (i > 1 && norm_previous <= norm_before && norm_previous <= norm) {
      const double lower = norm_previous - (std::max(norm_before, norm) - norm_previous);
      if (lower < bound[0]) {
        bound = {lower, bound[0]};
        bounded = {i - 1, bounded[0]};
      } else if (lower < bound[1]) {
        bound[1] = lower;
        bounded[1] = i - 1;
      }
    }
    if (i > 0 && norm_previous <= norm_before && norm_previous <= norm) {
      if (norm_previous < best_norm) {
        second_norm = best_norm;
        second = best;
        best_norm = norm_previous;
        best = i - 1;
      } else if (norm_previous < second_norm && i - 1 != best) {
        second_norm = norm_previous;
        second = i - 1;
      }
    }
    norm_before = norm_previous;
    norm_previous = norm;
    last = v;
    return true;
  };
  const double turn = analysis::TurnAlongGrid(w_, return_difference, at, visit);
  if (std::isnan(turn)) return ended;
  if (norm_previous <= norm_before && norm_previous < best_norm) {
    best_norm = norm_previous;
    best = n - 1;
  }
  const int encirclements = analysis::ClockwiseEncirclements(
      return_difference(0) - 1.0, w_.front(), open_loop_.integrators(), turn,
      loop_ == Loop::kSampled ? std::complex<double>(1.0) : last);

  Verdict verdict;
  verdict.stable = open_loop_.unstable + encirclements == 0;
  verdict.Ms = 1.0 / std::sqrt(best_norm);
  verdict.Ms_frequency_rad_per_s = w_[best];
  if (loop_ == Loop::kContinuous) {
    // The limit w -> inf: 1 for a strictly proper loop.
    const double limit = analysis::MsAtInfinity(loop_at_infinity, delay_s);
    if (limit > verdict.Ms) {
      verdict.Ms = limit;
      verdict.Ms_frequency_rad_per_s = HUGE_VAL;
    }
  }
  const auto sensitivity = [&](double w) { return 1.0 / std::abs(at(w)); };
  std::array<double, 3> envelope = {-1.0, -1.0, -1.0};
  if (loop_norm_max >= 0.0) {
    const double gain = std::sqrt(loop_norm_max);
    envelope[0] = analysis::RippleEnvelope(1.0, gain);
    envelope[1] = gain * envelope[0];
  }
  if (ks_envelope_max >= 0.0) envelope[2] = std::sqrt(ks_envelope_max);
  const std::array<std::size_t, 3> envelope_at = {loop_norm_at, loop_norm_at, ks_envelope_at};
  // The tops of the deadtime's ripple under envelope k's largest grid value, where that
  // exceeds `value` (and `limit`, below which the envelope already settles the check):
  // envelope k of m = numerator/|1 + L|.
  const auto ripple_top = [&](int k, double value, double limit, const auto& m,
                              const auto& numerator) -> analysis::RipplePeak {
    const double bound = envelope[k];
    if (!(bound > value) || !(bound > limit)) return {value, 0.0};
    const std::size_t i = envelope_at[k];
    const std::function<double(double)> e = [&](double w) {
      return analysis::RippleEnvelope(numerator(w), std::abs(at(w) - 1.0));
    };
    const double w_star = std::isfinite(bound) ? analysis::MaximizeFrequency(
                                                     e, w_[i - 1], w_[i + 1], kPeakLogTolerance)
                                               : w_[i];
    return analysis::RippleTop(
        m, e, [&](double w) { return at(w) - 1.0; }, w_star, delay_s, value, kPeakLogTolerance);
  };
  // The two lowest grid minima, then the dips that could lie below the lowest grid value.
  const std::array<std::size_t, 4> refine = {best, second, bound[0] < best_norm ? bounded[0] : n,
                                             bound[1] < best_norm ? bounded[1] : n};
  // A grid point's neighbours, to refine it between; an end's one neighbour and itself, where
  // a dip can hide too (the sampled grid's last step below Nyquist).
  const auto lower_of = [&](std::size_t i) { return w_[i == 0 ? 0 : i - 1]; };
  const auto upper_of = [&](std::size_t i) { return w_[i + 1 >= n ? n - 1 : i + 1]; };
  for (std::size_t k = 0; k < refine.size(); ++k) {
    const std::size_t i = refine[k];
    if (i >= n) continue;
    if (k >= 2 && (i == best || i == second)) continue;
    const double w =
        analysis::MaximizeFrequency(sensitivity, lower_of(i), upper_of(i), kRefineLogTolerance);
    const double value = sensitivity(w);
    if (value > verdict.Ms) {
      verdict.Ms = value;
      verdict.Ms_frequency_rad_per_s = w;
    }
  }
  if (envelope[0] > verdict.Ms && !(stop != nullptr && !verdict.stable)) {
    const analysis::RipplePeak top = ripple_top(0, verdict.Ms, stop != nullptr ? stop->ms : 0.0,
                                                sensitivity, [](double) { return 1.0; });
    if (top.value > verdict.Ms) {
      verdict.Ms = top.value;
      verdict.Ms_frequency_rad_per_s = top.frequency_rad_per_s;
    }
  }
  if (stop != nullptr && (!verdict.stable || verdict.Ms > stop->ms)) return verdict;
  // Mt and Mks: the grid's largest (ends included), the limits w -> 0+ and (continuous)
  // w -> inf, and each refined at its candidate maxima (GridPeaks). Every screened controller
  // integrates, so as w -> 0+ |T| -> 1 and C S -> 1/G(0) (0 for an integrating plant).
  const auto peak = [&](const GridPeaks& peaks, double at_zero, double at_infinity, double limit,
                        const auto& magnitude, int k, const auto& numerator) {
    double value = std::max(std::sqrt(peaks.largest), at_zero);
    if (loop_ == Loop::kContinuous) {
      value = std::max(value, at_infinity * analysis::MsAtInfinity(loop_at_infinity, delay_s));
    }
    if (value > limit) return value;
    for (std::size_t k = 0; k < peaks.at.size(); ++k) {
      const std::size_t i = peaks.at[k];
      if (i == 0) continue;
      if (std::find(peaks.at.begin(), peaks.at.begin() + static_cast<std::ptrdiff_t>(k), i) !=
          peaks.at.begin() + static_cast<std::ptrdiff_t>(k)) {
        continue;
      }
      // Against a limit, a peak whose ceiling (with a fourfold margin) lies below it cannot
      // reach it: its grid value stands.
      if (limit < HUGE_VAL && std::sqrt(peaks.ceiling[k]) < limit) continue;
      const double w =
          analysis::MaximizeFrequency(magnitude, w_[i - 1], w_[i + 1], kPeakLogTolerance);
      value = std::max(value, magnitude(w));
      if (value > limit) return value;
    }
    // The sampled grid's last step below Nyquist, where the value rises to the end: a peak
    // there lies between the two (the continuous grid's end has the limit w -> inf instead).
    if (loop_ == Loop::kSampled && peaks.visited == n && peaks.previous >= peaks.before) {
      const double w =
          analysis::MaximizeFrequency(magnitude, w_[n - 2], w_[n - 1], kPeakLogTolerance);
      value = std::max(value, magnitude(w));
      if (value > limit) return value;
    }
    return ripple_top(k, value, limit < HUGE_VAL ? limit : 0.0, magnitude, numerator).value;
  };
  if (form_.mt) {
    const double limit = stop != nullptr ? stop->mt : HUGE_VAL;
    verdict.Mt = peak(
        t_peaks, 1.0, std::abs(loop_at_infinity), limit,
        [&](double w) {
          const std::complex<double> v = at(w);
          return std::abs(v - 1.0) / std::abs(v);
        },
        1, [&](double w) { return std::abs(at(w) - 1.0); });
    if (verdict.Mt > limit) return verdict;
  }
  if (form_.mks) {
    const double limit = stop != nullptr ? stop->mks : HUGE_VAL;
    verdict.Mks = peak(
        ks_peaks, control_at_zero_, std::abs(controller_at_infinity), limit,
        [&](double w) {
          const std::complex<double> C = ControllerAt(Kp, Ti, Td, N, Tf, w);
          return std::abs(C) / std::abs(1.0 + C * PlantAt(w));
        },
        2, [&](double w) { return std::abs(ControllerAt(Kp, Ti, Td, N, Tf, w)); });
  }
  return verdict;
}

}  // namespace identune::design
