// The exact fractional-delay zero-order hold of discretization.h for the all-pole
// process models (numerator b0, monic denominator of order N fixed at compile time),
// written for any scalar type: double, or a dual number such as ceres::Jet, so that
// identification can differentiate the simulated output exactly with respect to the
// model parameters and the deadtime.
//
//   const std::array<double, 2> a = {81.15, 1813.0};          // s^2 + a1 s + a2
//   const auto zoh = DiscretiseAllPole<double, 2>(a, 0.0188, 0.001);
//
// Same math as SampledPlant (controllable canonical form, theta = d Ts + eps, integrals
// read off e^([[A, B], [0, 0]] t)); the matrix exponential is computed by scaling and
// squaring with a degree-16 Taylor polynomial, which needs only + and *, so dual numbers
// pass through it. Its truncation error is below 1e-19 relative once the scaled matrix
// has norm <= 1/2, far inside double precision.
//
// The delay is split on its value: d = floor(theta/Ts) is piecewise constant and eps
// carries the derivative, so d(output)/d(theta) is exact (one-sided at whole samples,
// where the map is continuous).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace identune::analysis {

/// The plain value of a scalar: the double itself. Specialise for other scalar types
/// (ident does so for ceres::Jet) to give their real part.
template <typename T>
struct ScalarValue {
  static double Of(const T& value) { return value; }
};

/// theta = delay_samples Ts + fraction_s, 0 <= fraction_s < Ts. A quotient a hair below a
/// whole number (rounding in theta/Ts) counts as that whole number.
struct DelaySplit {
  int delay_samples = 0;
  double fraction_s = 0.0;
};
inline DelaySplit SplitDelay(double theta_s, double Ts) {
  DelaySplit split;
  split.delay_samples = static_cast<int>(std::floor(theta_s / Ts));
  split.fraction_s = theta_s - split.delay_samples * Ts;
  if (Ts - split.fraction_s <= 1e-12 * Ts) {
    ++split.delay_samples;
    split.fraction_s = 0.0;
  }
  if (split.fraction_s < 0.0) split.fraction_s = 0.0;
  return split;
}

/// x[k+1] = Phi x[k] + Gamma_a u[k-d-1] + Gamma_b u[k-d] for the canonical realisation
/// x1' = -a1 x1 - ... - aN xN + u, x(i+1)' = x(i); the output is b0 x_N.
// An M x M matrix, row-major (M a small compile-time order).
template <typename T, int M>
using Square = std::array<T, static_cast<std::size_t>(M) * M>;

template <typename T, int N>
struct AllPoleZoh {
  Square<T, N> phi{};  ///< row-major
  std::array<T, N> gamma_a{};
  std::array<T, N> gamma_b{};
  int delay_samples = 0;
};

namespace internal {

template <typename T, int M>
Square<T, M> Multiply(const Square<T, M>& a, const Square<T, M>& b) {
  Square<T, M> c;
  for (int i = 0; i < M; ++i) {
    for (int j = 0; j < M; ++j) {
      T sum = a[i * M] * b[j];
      for (int k = 1; k < M; ++k) sum += a[i * M + k] * b[k * M + j];
      c[i * M + j] = sum;
    }
  }
  return c;
}

// e^a by scaling and squaring with a degree-16 Taylor polynomial (Horner form).
template <typename T, int M>
Square<T, M> Exponential(Square<T, M> a) {
  double norm = 0.0;  // infinity norm of the value part
  for (int i = 0; i < M; ++i) {
    double row = 0.0;
    for (int j = 0; j < M; ++j) row += std::abs(ScalarValue<T>::Of(a[i * M + j]));
    norm = std::max(norm, row);
  }
  int squarings = 0;
  double scale = 1.0;
  while (norm * scale > 0.5) {
    scale *= 0.5;
    ++squarings;
  }
  for (T& v : a) v *= scale;
  Square<T, M> result;
  for (int i = 0; i < M * M; ++i) result[i] = static_cast<T>(i % (M + 1) == 0 ? 1.0 : 0.0);
  for (int k = 16; k >= 1; --k) {
    result = Multiply<T, M>(a, result);
    for (int i = 0; i < M * M; ++i) {
      result[i] = result[i] * (1.0 / k) + (i % (M + 1) == 0 ? 1.0 : 0.0);
    }
  }
  for (int s = 0; s < squarings; ++s) result = Multiply<T, M>(result, result);
  return result;
}

// e^(A t) and int_0^t e^(A s) ds B for the canonical (A, B) of the denominator a.
template <typename T, int N>
void HoldIntegrals(const std::array<T, N>& a, const T& t, Square<T, N>& exp_at,
                   std::array<T, N>& integral_b) {
  constexpr int M = N + 1;
  Square<T, M> m;
  for (T& v : m) v = static_cast<T>(0.0);
  for (int j = 0; j < N; ++j) m[j] = -a[j] * t;
  for (int i = 1; i < N; ++i) m[i * M + i - 1] = t;
  m[N] = t;  // B = e1, scaled by t
  const Square<T, M> e = Exponential<T, M>(m);
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) exp_at[i * N + j] = e[i * M + j];
    integral_b[i] = e[i * M + N];
  }
}

}  // namespace internal

/// @param a       denominator coefficients a1..aN of s^N + a1 s^(N-1) + ... + aN
/// @param theta_s deadtime [s], value >= 0
/// @param Ts      sample time [s] > 0
template <typename T, int N>
AllPoleZoh<T, N> DiscretiseAllPole(const std::array<T, N>& a, const T& theta_s, double Ts) {
  const DelaySplit split = SplitDelay(ScalarValue<T>::Of(theta_s), Ts);
  const T eps = theta_s - split.delay_samples * Ts;  // value split.fraction_s (or ~0)
  Square<T, N> late_exp{}, early_exp{};
  std::array<T, N> late_integral{}, early_integral{};
  internal::HoldIntegrals<T, N>(a, static_cast<T>(Ts) - eps, late_exp, late_integral);
  internal::HoldIntegrals<T, N>(a, eps, early_exp, early_integral);
  AllPoleZoh<T, N> zoh;
  zoh.delay_samples = split.delay_samples;
  zoh.phi = internal::Multiply<T, N>(late_exp, early_exp);
  zoh.gamma_b = late_integral;
  for (int i = 0; i < N; ++i) {
    T sum = late_exp[i * N] * early_integral[0];
    for (int j = 1; j < N; ++j) sum += late_exp[i * N + j] * early_integral[j];
    zoh.gamma_a[i] = sum;
  }
  return zoh;
}

}  // namespace identune::analysis
