#include "identune/design/loop_screen.h"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "identune/analysis/error.h"
#include "identune/analysis/frequency_response.h"
#include "identune/analysis/frequency_search.h"
#include "identune/design/refined_pid.h"

namespace identune::design {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kPointsPerDecade = 100.0;
constexpr double kNegligibleLoopGain = 1e-3;
constexpr double kCos30Squared = 0.75;
constexpr double kRefineLogTolerance = 1e-9;

// C(jw) of the refined PID's feedback path in real arithmetic:
//   1/(j w Ti) = -j/(w Ti),  j w Td/(1 + j w Td/N) = N (x^2 + j x)/(1 + x^2), x = w Td/N.
std::complex<double> ContinuousPid(double Kp, double Ti, double Td, double N, double w) {
  const double x = w * Td / N;
  const double lag = 1.0 / (1.0 + x * x);
  return {Kp * (1.0 + N * x * x * lag), Kp * (N * x * lag - 1.0 / (w * Ti))};
}

// Whether the short step a -> b of 1 + L crosses the negative real axis, where atan2
// jumps by 2 pi: +1 counter-clockwise (upper to lower half), -1 clockwise, else 0. The
// halves follow atan2's sign convention so that arg(b) - arg(a) + 2 pi crossing is the
// step's true turn.
int CutCrossing(std::complex<double> a, std::complex<double> b) {
  if (a.real() >= 0.0 && b.real() >= 0.0) return 0;
  const bool a_upper = !std::signbit(a.imag()), b_upper = !std::signbit(b.imag());
  if (a_upper == b_upper) return 0;
  return a_upper ? 1 : -1;
}

bool TurnsFar(std::complex<double> a, std::complex<double> b) {
  const double dot = a.real() * b.real() + a.imag() * b.imag();
  return dot <= 0.0 || dot * dot < kCos30Squared * std::norm(a) * std::norm(b);
}

}  // namespace

LoopScreen::LoopScreen(const analysis::TransferFunction& plant, Loop loop, const Range& range,
                       double N, double Ts)
    : plant_(plant), sampled_(plant, Ts), loop_(loop), N_(N), Ts_(Ts) {
  if (!(range.Kp_max > 0.0 && range.Ti_max > 0.0 && range.Td_max >= 0.0) ||
      !std::isfinite(range.Kp_max) || !std::isfinite(range.Ti_max) ||
      !std::isfinite(range.Td_max)) {
    throw InvalidInput("screen range needs finite Kp_max > 0, Ti_max > 0, Td_max >= 0");
  }
  if (!std::isfinite(N) || N <= 0.0) throw InvalidInput(fmt::format("N {} is not positive", N));
  if (loop == Loop::kContinuous && plant.delay_s() > 0.0 && plant.is_biproper()) {
    throw InvalidInput("a biproper plant with deadtime has a Nyquist curve that does not end");
  }
  // Open-loop poles: integrators, unstable ones, and the features that set the grid.
  double scale = 1.0;
  for (const double c : plant.den()) scale = std::max(scale, std::abs(c));
  std::vector<double> features = {1.0 / range.Ti_max};
  if (plant.delay_s() > 0.0) features.push_back(1.0 / plant.delay_s());
  for (const auto& z : plant.Zeros()) {
    if (std::abs(z) > 1e-12 * scale) features.push_back(std::abs(z));
  }
  // Exact integrators (trailing zero coefficients) are counted before root finding, which
  // would split a double one into +-1e-8 j.
  std::vector<double> den = plant.den();
  while (den.size() > 1 && den.back() == 0.0) {
    den.pop_back();
    if (loop == Loop::kContinuous) ++integrators_;
  }
  for (const auto& p : analysis::TransferFunction({1.0}, den).Poles()) {
    if (std::abs(p) <= 1e-12 * scale) {
      if (loop == Loop::kContinuous) ++integrators_;
      continue;
    }
    features.push_back(std::abs(p));
    if (loop == Loop::kContinuous) {
      if (std::abs(p.real()) <= 1e-12 * std::abs(p)) {
        throw InvalidInput(fmt::format(
            "open-loop pole {}{:+}j on the imaginary axis: only poles at s = 0 are supported",
            p.real(), p.imag()));
      }
      unstable_poles_ += p.real() > 0.0 ? 1 : 0;
    }
  }
  if (loop == Loop::kSampled && sampled_.state_dimension() > 0) {
    const Eigen::VectorXcd eigenvalues = sampled_.Phi().eigenvalues();
    for (Eigen::Index i = 0; i < eigenvalues.size(); ++i) {
      const std::complex<double> p = eigenvalues(i);
      if (std::abs(p - 1.0) < 1e-9) {
        ++integrators_;
      } else if (std::abs(std::abs(p) - 1.0) < 1e-12) {
        throw InvalidInput("open-loop pole on the unit circle other than z = 1");
      } else if (std::abs(p) > 1.0) {
        ++unstable_poles_;
      }
    }
  }
  ++integrators_;  // the controller's

  const double lo = 1e-3 * *std::min_element(features.begin(), features.end());
  double hi = 0.0;
  if (loop == Loop::kSampled) {
    hi = kPi / Ts;
  } else {
    const double loop_gain_max = range.Kp_max * (1.0 + N);
    hi = 1e3 * *std::max_element(features.begin(), features.end());
    for (int i = 0; i < 60 && loop_gain_max * std::abs(plant.Evaluate({0.0, hi})) >= 1e-3; ++i) {
      hi *= 3.0;
    }
  }
  if (!(hi > lo)) throw InvalidInput("the plant's features lie above the Nyquist frequency");
  const int count = static_cast<int>(std::ceil(std::log10(hi / lo) * kPointsPerDecade)) + 1;
  w_ = analysis::LogSpace(lo, hi, count);
  if (loop == Loop::kSampled) w_.back() = kPi / Ts;
  for (const double w : w_) {
    plant_on_grid_.push_back(PlantAt(w));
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

std::complex<double> LoopScreen::ControllerAt(double Kp, double Ti, double Td, double w) const {
  if (loop_ == Loop::kContinuous) return ContinuousPid(Kp, Ti, Td, N_, w);
  const PidCoefficients c = Discretise(PidGains(Kp, Ti, Td, 1.0, N_), Ts_);
  const std::complex<double> q = std::polar(1.0, -w * Ts_);
  return c.Kp + c.bi * q / (1.0 - q) + c.bd * (1.0 - q) / (1.0 - c.ad * q);
}

LoopScreen::Verdict LoopScreen::Check(double Kp, double Ti, double Td) const {
  // The sampled controller's coefficients do not change along the grid: compute once.
  PidCoefficients c;
  if (loop_ == Loop::kSampled) c = Discretise(PidGains(Kp, Ti, Td, 1.0, N_), Ts_);
  const auto return_difference = [&](std::size_t i) {
    const std::complex<double> C =
        loop_ == Loop::kContinuous
            ? ContinuousPid(Kp, Ti, Td, N_, w_[i])
            : c.Kp + c.bi * integral_factor_[i] +
                  c.bd * derivative_factor_[i] / (1.0 - c.ad * z_inverse_[i]);
    return 1.0 + C * plant_on_grid_[i];
  };
  const auto at = [&](double w) { return 1.0 + ControllerAt(Kp, Ti, Td, w) * PlantAt(w); };

  // Winding: total turn of 1 + L = arg(last) - arg(first) + 2 pi (cut crossings), plus the
  // turn from w -> 0+, where L ~ K0/(j w)^n, to the first grid point.
  int crossings = 0;
  std::function<void(double, double, std::complex<double>, std::complex<double>, int)> subdivide =
      [&](double a, double b, std::complex<double> va, std::complex<double> vb, int depth) {
        if (depth < 40 && TurnsFar(va, vb)) {
          const double m = std::sqrt(a * b);
          const std::complex<double> vm = at(m);
          subdivide(a, m, va, vm, depth + 1);
          subdivide(m, b, vm, vb, depth + 1);
          return;
        }
        crossings += CutCrossing(va, vb);
      };
  const std::size_t n = w_.size();
  std::complex<double> previous = return_difference(0);
  const std::complex<double> first = previous;
  double best_norm = std::norm(previous), second_norm = HUGE_VAL;
  std::size_t best = 0, second = n;
  double norm_before = HUGE_VAL, norm_previous = best_norm;
  for (std::size_t i = 1; i < n; ++i) {
    const std::complex<double> v = return_difference(i);
    if (TurnsFar(previous, v)) {
      subdivide(w_[i - 1], w_[i], previous, v, 0);
    } else {
      crossings += CutCrossing(previous, v);
    }
    // Local minima of |1 + L| at i - 1: keep the two lowest.
    const double norm = std::norm(v);
    if (norm_previous <= norm_before && norm_previous <= norm) {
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
    previous = v;
  }
  if (norm_previous <= norm_before && norm_previous < best_norm) {
    best_norm = norm_previous;
    best = n - 1;
  }

  const std::complex<double> low =
      first - 1.0;  // L at the first grid point; its phase starts at -n pi/2 (+ pi if K0 < 0)
  const double low_sign =
      (low * std::pow(std::complex<double>(0.0, w_.front()), integrators_)).real();
  const double start = -integrators_ * kPi / 2.0 - (low_sign < 0.0 ? kPi : 0.0);
  double lead_in = std::arg(first) - start;
  lead_in -= 2.0 * kPi * std::round(lead_in / (2.0 * kPi));
  const double total = lead_in + std::arg(previous) - std::arg(first) + 2.0 * kPi * crossings;
  const double winding = (2.0 * total - integrators_ * kPi) / (2.0 * kPi);
  const int encirclements = -static_cast<int>(std::lround(winding));

  Verdict verdict;
  verdict.stable = unstable_poles_ + encirclements == 0;
  verdict.Ms = 1.0 / std::sqrt(best_norm);
  verdict.Ms_frequency_rad_per_s = w_[best];
  const auto sensitivity = [&](double w) { return 1.0 / std::abs(at(w)); };
  for (const std::size_t i : {best, second}) {
    if (i == 0 || i + 1 >= n) continue;
    const double w =
        analysis::MaximiseFrequency(sensitivity, w_[i - 1], w_[i + 1], kRefineLogTolerance);
    const double value = sensitivity(w);
    if (value > verdict.Ms) {
      verdict.Ms = value;
      verdict.Ms_frequency_rad_per_s = w;
    }
  }
  return verdict;
}

}  // namespace identune::design
