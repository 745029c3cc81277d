// The single definition of one step of the exact ZOH plant (discretization.h):
//
//   y[k]   = C x[k] (+ D u_delayed, added by the caller where D != 0)
//   x[k+1] = Gamma_a u[k-d-1] + Gamma_b u[k-d] + Phi x[k]
//
// Every simulator in identune (Simulate, PlantStepper, the tuner's TrackingCost, the fit's
// output-error simulation with dual numbers) runs these two functions, so results that
// must agree to the bit (the tuner's ISE and the analysed step response) agree by
// construction. The order of the sums is part of the contract: gamma terms first, then
// Phi's row from column 0 up; the output from state 0 up. The libraries are compiled with
// -ffp-contract=off (cmake/identuneLibrary.cmake), so no fused multiply-add changes a
// rounding.
//
//   AdvanceState<double>(n, phi, gamma_a, gamma_b, x, u_old, u_new, next);
//
// T is double or a dual number (ceres::Jet, for exact derivatives of the fit); U, the
// input's type, may be plain double for a dual-number state (a recorded input), which is
// cheaper. n is the state dimension; a caller that knows it at compile time passes a
// constant and the loops unroll.
#pragma once

#include <vector>

#include "identune/analysis/discretization.h"

namespace identune::analysis {

/// A SampledPlant's matrices as AdvanceState and StateOutput read them: Phi row-major.
struct FlatPlant {
  std::vector<double> phi, gamma_a, gamma_b, c;
};
inline FlatPlant Flatten(const SampledPlant& plant) {
  FlatPlant flat;
  const int n = plant.state_dimension();
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) flat.phi.push_back(plant.Phi()(i, j));
    flat.gamma_a.push_back(plant.Gamma_a()(i));
    flat.gamma_b.push_back(plant.Gamma_b()(i));
    flat.c.push_back(plant.C()(i));
  }
  return flat;
}

/// next = Gamma_a u_old + Gamma_b u_new + Phi x, Phi row-major n x n. next != x.
template <typename T, typename U>
inline void AdvanceState(int n, const T* phi, const T* gamma_a, const T* gamma_b, const T* x,
                         const U& u_old, const U& u_new, T* next) {
  for (int i = 0; i < n; ++i) {
    T value = gamma_a[i] * u_old + gamma_b[i] * u_new;
    for (int j = 0; j < n; ++j) value += phi[i * n + j] * x[j];
    next[i] = value;
  }
}

/// C x, summed from state 0 up; 0 for n = 0 (a static plant).
template <typename T>
inline T StateOutput(int n, const T* c, const T* x) {
  if (n == 0) return static_cast<T>(0.0);
  T y = c[0] * x[0];
  for (int i = 1; i < n; ++i) y += c[i] * x[i];
  return y;
}

}  // namespace identune::analysis
