// The refined PID's feedback path C (refined_pid.h) at a point, the single definition that
// the tuner's screen evaluates on its grid (loop_screen.cpp) and that DiscreteFeedback and
// PidGains::Feedback expand into polynomials (refined_pid.cpp).
//
//   sampled, q = z^-1:  C = Kp + bi I + bd Delta / (1 - ad q),
//                       I = q / (1 - q), Delta = 1 - q   (the screen keeps I and Delta per
//                       grid point: they do not depend on the gains)
//   continuous:         C = Kp (1 + 1/(Ti s) + Td s / (1 + Td s / N)); the set-point path
//                       F = Kp (b + 1/(Ti s)) is the same form with weight b and Td = 0
//
// The sampled form's T is std::complex<double> (a frequency response) or Rational (a
// transfer function); the continuous form's point is a Rational s or an ImaginaryAxisPoint.
#pragma once

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <numbers>
#include <vector>

#include "identune/design/refined_pid.h"

namespace identune::design::detail {

template <typename T>
T SampledPid(const PidCoefficients& c, const T& integral, const T& delta, const T& q) {
  return c.Kp + c.bi * integral + c.bd * delta / (1.0 - c.ad * q);
}

inline std::complex<double> SampledPidAt(const PidCoefficients& c, std::complex<double> q) {
  return SampledPid(c, q / (1.0 - q), 1.0 - q, q);
}

// The measurement filter's Fd = f0/(1 - f1 q - f2 q^2), q = z^-1 (refined_pid.h).
inline std::complex<double> SampledFilterAt(const PidCoefficients& c, std::complex<double> q) {
  return c.f0 / (1.0 - c.f1 * q - c.f2 * (q * q));
}

// The whole sampled feedback path, with the measurement filter when there is one (its ad
// is 0, so SampledPid's derivative has no pole of its own).
inline std::complex<double> SampledFeedbackAt(const PidCoefficients& c, std::complex<double> q) {
  const std::complex<double> pid = SampledPidAt(c, q);
  return c.filter_order == 0 ? pid : pid * SampledFilterAt(c, q);
}

// A ratio of polynomials, coefficients of ascending powers (of z^-1 as DiscreteFilter
// holds them; of s reversed into a TransferFunction), with just the arithmetic the forms
// use. A term whose numerator is zero is dropped from a sum, so a PI or a P controller
// comes out in its reduced order.
struct Rational {
  std::vector<double> num = {0.0}, den = {1.0};

  bool is_zero() const {
    return std::all_of(num.begin(), num.end(), [](double v) { return v == 0.0; });
  }
};

inline std::vector<double> Multiply(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> p(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t j = 0; j < b.size(); ++j) p[i + j] += a[i] * b[j];
  }
  return p;
}

inline std::vector<double> Add(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> p(std::max(a.size(), b.size()), 0.0);
  for (std::size_t i = 0; i < a.size(); ++i) p[i] += a[i];
  for (std::size_t i = 0; i < b.size(); ++i) p[i] += b[i];
  return p;
}

inline Rational operator+(const Rational& a, const Rational& b) {
  if (a.is_zero()) return b;
  if (b.is_zero()) return a;
  if (a.den == b.den) return {Add(a.num, b.num), a.den};
  return {Add(Multiply(a.num, b.den), Multiply(b.num, a.den)), Multiply(a.den, b.den)};
}
inline Rational operator*(double k, const Rational& a) {
  Rational p = a;
  for (double& v : p.num) v *= k;
  return p;
}
inline Rational operator*(const Rational& a, const Rational& b) {
  return {Multiply(a.num, b.num), Multiply(a.den, b.den)};
}
inline Rational operator/(const Rational& a, const Rational& b) {
  return {Multiply(a.num, b.den), Multiply(a.den, b.num)};
}
inline Rational operator+(double k, const Rational& a) { return Rational{{k}, {1.0}} + a; }
inline Rational operator-(double k, const Rational& a) { return k + (-1.0 * a); }
inline Rational operator/(double k, const Rational& a) { return Rational{{k}, {1.0}} / a; }

// The continuous form's two terms at a point s. A Rational s gives the transfer function;
// at s = j w (ImaginaryAxisPoint, w [rad/s]) they have closed forms in real arithmetic,
//   1/(j w Ti) = -j/(w Ti),  j w Td/(1 + j w Td/N) = N (x^2 + j x)/(1 + x^2), x = w Td/N,
// which the screen evaluates on every grid point of every candidate (no complex division).
struct ImaginaryAxisPoint {
  double w = 0.0;
};

inline Rational IntegralTerm(double Ti, const Rational& s) {
  return std::isinf(Ti) ? Rational{} : 1.0 / (Ti * s);
}
// Ti = +infinity gives -j 0: no term.
inline std::complex<double> IntegralTerm(double Ti, ImaginaryAxisPoint s) {
  return {0.0, -1.0 / (s.w * Ti)};
}

inline Rational DerivativeTerm(double Td, double N, const Rational& s) {
  return Td * s / (1.0 + Td / N * s);
}
inline std::complex<double> DerivativeTerm(double Td, double N, ImaginaryAxisPoint s) {
  const double x = s.w * Td / N;
  const double lag = 1.0 / (1.0 + x * x);
  return {N * x * x * lag, N * x * lag};
}

// The continuous paths, written once for any point type S: a Rational in s (the transfer
// functions, PidGains::Feedback and SetPoint) or an ImaginaryAxisPoint (the screen's inner
// loop). The feedback path is weight 1 with the derivative; the set-point path
// F = Kp (b + 1/(Ti s)) is weight b with Td = 0. Ti = +infinity: no integral term.
template <typename S>
auto ContinuousPidPath(double Kp, double weight, double Ti, double Td, double N, const S& s) {
  return Kp * (weight + IntegralTerm(Ti, s) + DerivativeTerm(Td, N, s));
}

// C(j w) [rad/s], the feedback path on the imaginary axis.
inline std::complex<double> ContinuousPidAt(double Kp, double Ti, double Td, double N, double w) {
  return ContinuousPidPath(Kp, 1.0, Ti, Td, N, ImaginaryAxisPoint{w});
}

// The measurement filter F (refined_pid.h), order 1 or 2, at a point.
inline Rational FilterTerm(int order, double Tf, const Rational& s) {
  if (order == 1) return 1.0 / (1.0 + Tf * s);
  return 1.0 / (1.0 + (std::numbers::sqrt2 * Tf) * s + (Tf * Tf) * (s * s));
}
// At s = j w, x = w Tf, in real arithmetic as the terms above:
//   1/(1 + j x) = (1 - j x)/(1 + x^2),
//   1/(1 - x^2 + j sqrt2 x) = (1 - x^2 - j sqrt2 x)/(1 + x^4).
inline std::complex<double> FilterTerm(int order, double Tf, ImaginaryAxisPoint s) {
  const double x = s.w * Tf;
  const double x2 = x * x;
  if (order == 1) {
    const double lag = 1.0 / (1.0 + x2);
    return {lag, -x * lag};
  }
  const double lag = 1.0 / (1.0 + x2 * x2);
  return {(1.0 - x2) * lag, -std::numbers::sqrt2 * x * lag};
}

inline Rational IdealDerivativeTerm(double Td, const Rational& s) { return Td * s; }
inline std::complex<double> IdealDerivativeTerm(double Td, ImaginaryAxisPoint s) {
  return {0.0, s.w * Td};
}

// The feedback path with a measurement filter: Kp (1 + 1/(Ti s) + Td s) F(s).
template <typename S>
auto FilteredPidPath(double Kp, double Ti, double Td, int order, double Tf, const S& s) {
  return Kp * ((1.0 + IntegralTerm(Ti, s) + IdealDerivativeTerm(Td, s)) * FilterTerm(order, Tf, s));
}

inline std::complex<double> FilteredPidAt(double Kp, double Ti, double Td, int order, double Tf,
                                          double w) {
  return FilteredPidPath(Kp, Ti, Td, order, Tf, ImaginaryAxisPoint{w});
}

// C(s) of `gains`, with or without its measurement filter.
template <typename S>
auto ContinuousFeedback(const PidGains& gains, const S& s) {
  const MeasurementFilter& f = gains.filter();
  if (f.order == 0) return ContinuousPidPath(gains.Kp(), 1.0, gains.Ti(), gains.Td(), gains.N(), s);
  return FilteredPidPath(gains.Kp(), gains.Ti(), gains.Td(), f.order, f.Tf, s);
}

}  // namespace identune::design::detail
