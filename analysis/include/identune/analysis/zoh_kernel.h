// The single definition of the exact fractional-delay zero-order hold of
// discretization.h, written for any scalar type: double, or a dual number such as
// ceres::Jet, so that identification can differentiate the simulated output exactly with
// respect to the model parameters and the deadtime. SampledPlant (any order, double) and
// DiscretizeAllPole (the all-pole process models, order N fixed at compile time) both run
// it, so the fit's simulation and Simulate discretise identically by construction.
//
//   const std::array<double, 2> a = {81.15, 1813.0};          // s^2 + a1 s + a2
//   const auto zoh = DiscretizeAllPole<double, 2>(a, 0.0188, 0.001);
//
// Math (discretization.h): controllable canonical form of the monic denominator,
// theta = d Ts + eps, integrals read off e^([[A, B], [0, 0]] t). Phi and the Gammas
// depend only on the denominator; a numerator enters through C and D alone. The matrix
// exponential is computed by scaling and squaring with a degree-16 Taylor polynomial,
// which needs only + and *, so dual numbers pass through it. Its truncation error is below
// 1e-19 relative once the scaled matrix has norm <= 1/2, far inside double precision;
// the matrix is balanced first (exactly, by powers of two), which keeps the squarings,
// and their rounding, few: Phi and the Gammas are within a few 1e-15 relative of closed
// forms (zoh_kernel_test.cpp).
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

// The kernel works on caller-provided row-major storage with the order n given at run
// time, so that one definition serves both callers: DiscretizeAllPole (N fixed at compile
// time, std::array storage, dual numbers) and SampledPlant (any order, double). The
// operations and their order are the same for both, so equal inputs give equal bits.

// c = a b for m x m matrices; c aliases neither a nor b.
template <typename T>
inline void Multiply(int m, const T* a, const T* b, T* c) {
  for (int i = 0; i < m; ++i) {
    const T* row = a + static_cast<std::ptrdiff_t>(i) * m;
    for (int j = 0; j < m; ++j) {
      T sum = row[0] * b[j];
      for (int k = 1; k < m; ++k) sum += row[k] * b[k * m + j];
      c[i * m + j] = sum;
    }
  }
}

// a <- D^-1 a D with D = diag(scale), powers of two chosen so that each row and column of
// the value part have comparable off-diagonal norms (Parlett & Reinsch's balancing, radix
// 2, as LAPACK's dgebal without permutations). Powers of two make the similarity exact,
// for double and dual numbers alike. The companion matrices of process models are badly
// scaled (entries a_N t against t); balanced, their norm is near the spectral radius, so
// the exponential needs a few squarings instead of ten, each of which adds rounding.
template <typename T>
inline void Balance(int m, T* a, double* scale) {
  constexpr double kRadix = 2.0;
  constexpr int kMaxSweeps = 64;  // converges in a few; the bound only guards a pathology
  for (int i = 0; i < m; ++i) scale[i] = 1.0;
  for (int sweep = 0; sweep < kMaxSweeps; ++sweep) {
    bool changed = false;
    for (int i = 0; i < m; ++i) {
      double column = 0.0;
      double row = 0.0;
      for (int j = 0; j < m; ++j) {
        if (j == i) continue;
        column += std::abs(ScalarValue<T>::Of(a[j * m + i]));
        row += std::abs(ScalarValue<T>::Of(a[i * m + j]));
      }
      if (column == 0.0 || row == 0.0) continue;
      const double sum = column + row;
      double f = 1.0;
      while (column < row / kRadix) {
        f *= kRadix;
        column *= kRadix * kRadix;
      }
      while (column > row * kRadix) {
        f /= kRadix;
        column /= kRadix * kRadix;
      }
      if ((column + row) / f >= 0.95 * sum) continue;
      changed = true;
      scale[i] *= f;
      for (int j = 0; j < m; ++j) a[i * m + j] *= 1.0 / f;
      for (int j = 0; j < m; ++j) a[j * m + i] *= f;
    }
    if (!changed) break;
  }
}

// e^a by scaling and squaring with a degree-16 Taylor polynomial (Horner form), for an
// m x m matrix a (overwritten: it is balanced and scaled in place). The result goes to
// `result`; `scratch` is m x m workspace and `balance` m entries (D). None of them alias.
template <typename T>
inline void Exponential(int m, T* a, T* result, T* scratch, double* balance) {
  Balance(m, a, balance);
  double norm = 0.0;  // infinity norm of the value part
  for (int i = 0; i < m; ++i) {
    double row = 0.0;
    for (int j = 0; j < m; ++j) row += std::abs(ScalarValue<T>::Of(a[i * m + j]));
    norm = std::max(norm, row);
  }
  int squarings = 0;
  double shrink = 1.0;
  while (norm * shrink > 0.5) {
    shrink *= 0.5;
    ++squarings;
  }
  const int size = m * m;
  for (int i = 0; i < size; ++i) a[i] *= shrink;
  for (int i = 0; i < size; ++i) result[i] = static_cast<T>(i % (m + 1) == 0 ? 1.0 : 0.0);
  for (int k = 16; k >= 1; --k) {
    Multiply(m, a, result, scratch);
    for (int i = 0; i < size; ++i) {
      result[i] = scratch[i] * (1.0 / k) + (i % (m + 1) == 0 ? 1.0 : 0.0);
    }
  }
  for (int s = 0; s < squarings; ++s) {
    Multiply(m, result, result, scratch);
    for (int i = 0; i < size; ++i) result[i] = scratch[i];
  }
  // e^a = D e^(D^-1 a D) D^-1; the ratios are powers of two, exact.
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) result[i * m + j] *= balance[i] / balance[j];
  }
}

// Workspace of HoldIntegrals for order n: three (n + 1) x (n + 1) matrices.
constexpr int HoldWorkspaceSize(int n) { return 3 * (n + 1) * (n + 1); }

// e^(A t) (n x n, row-major) and int_0^t e^(A s) ds B for the canonical (A, B) of the
// monic denominator a1..an, read off e^([[A, B], [0, 0]] t). `scale` has n + 1 entries.
template <typename T>
inline void HoldIntegrals(int n, const T* a, const T& t, T* work, double* scale, T* exp_at,
                          T* integral_b) {
  const int m = n + 1;
  T* block = work;
  T* e = work + m * m;
  T* scratch = work + 2 * m * m;
  for (int i = 0; i < m * m; ++i) block[i] = static_cast<T>(0.0);
  for (int j = 0; j < n; ++j) block[j] = -a[j] * t;
  for (int i = 1; i < n; ++i) block[i * m + i - 1] = t;
  block[n] = t;  // B = e1, scaled by t
  Exponential(m, block, e, scratch, scale);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) exp_at[i * n + j] = e[i * m + j];
    integral_b[i] = e[i * m + n];
  }
}

// Workspace of DiscretizeCanonical for order n.
constexpr int DiscretizeWorkspaceSize(int n) { return HoldWorkspaceSize(n) + 2 * n * n + 2 * n; }

// The fractional-delay ZOH of the canonical realisation of the monic denominator a1..an:
// Phi (n x n, row-major), Gamma_a, Gamma_b as in discretization.h. Returns d, the whole
// samples of deadtime. `work` has DiscretizeWorkspaceSize(n) entries, `scale` n + 1.
template <typename T>
inline int DiscretizeCanonical(int n, const T* a, const T& theta_s, double Ts, T* work,
                               double* scale, T* phi, T* gamma_a, T* gamma_b) {
  const DelaySplit split = SplitDelay(ScalarValue<T>::Of(theta_s), Ts);
  // Value exactly split.fraction_s (0 where SplitDelay snaps or clamps, so that a dual
  // number and a double give the same matrices), derivative that of theta.
  const T eps = (theta_s - ScalarValue<T>::Of(theta_s)) + split.fraction_s;
  T* hold = work;
  T* late_exp = hold + HoldWorkspaceSize(n);
  T* early_exp = late_exp + n * n;
  T* early_integral = early_exp + n * n;
  HoldIntegrals(n, a, static_cast<T>(Ts) - eps, hold, scale, late_exp, gamma_b);
  HoldIntegrals(n, a, eps, hold, scale, early_exp, early_integral);
  Multiply(n, late_exp, early_exp, phi);
  for (int i = 0; i < n; ++i) {
    const T* row = late_exp + static_cast<std::ptrdiff_t>(i) * n;
    T sum = row[0] * early_integral[0];
    for (int j = 1; j < n; ++j) sum += row[j] * early_integral[j];
    gamma_a[i] = sum;
  }
  return split.delay_samples;
}

}  // namespace internal

/// @param a       denominator coefficients a1..aN of s^N + a1 s^(N-1) + ... + aN
/// @param theta_s deadtime [s], value >= 0
/// @param Ts      sample time [s] > 0
template <typename T, int N>
AllPoleZoh<T, N> DiscretizeAllPole(const std::array<T, N>& a, const T& theta_s, double Ts) {
  std::array<T, static_cast<std::size_t>(internal::DiscretizeWorkspaceSize(N))> work{};
  std::array<double, N + 1> scale{};
  AllPoleZoh<T, N> zoh;
  zoh.delay_samples =
      internal::DiscretizeCanonical(N, a.data(), theta_s, Ts, work.data(), scale.data(),
                                    zoh.phi.data(), zoh.gamma_a.data(), zoh.gamma_b.data());
  return zoh;
}

}  // namespace identune::analysis
