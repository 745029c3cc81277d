// The exact zero-order-hold (ZOH) equivalent of a plant with a deadtime that need not be
// a whole number of samples. This is how identune simulates recorded experiments and
// sampled-data loops: the input is held between samples, as a drive's DAC holds it, and
// the delay is kept as a continuous quantity.
//
//   const SampledPlant plant(g, 0.001);   // Ts = 1 ms; theta = 18.8 samples for Eq. 19
//   std::vector<double> y = Simulate(plant, u);                     (simulation.h)
//
// Math. G(s) is realised in controllable canonical form x' = A x + B u(t - theta),
// y = C x + D u(t - theta). Write theta = d Ts + eps with 0 <= eps < Ts. Over one sample
// the delayed, held input equals u[k-d-1] for the first eps seconds and u[k-d] for the
// rest, so
//
//   x[k+1] = Phi x[k] + Gamma_a u[k-d-1] + Gamma_b u[k-d]
//   y[k]   = C x[k] + D u_delayed(k Ts),   u_delayed = u[k-d-1] if eps > 0, else u[k-d]
//
// with Phi = e^(A Ts), Gamma_b = int_0^(Ts-eps) e^(A s) ds B and
// Gamma_a = e^(A (Ts-eps)) int_0^eps e^(A s) ds B. Each integral is read off the matrix
// exponential of the block matrix [[A, B], [0, 0]], so repeated and complex poles need no
// special cases. The map is continuous in theta: as eps -> Ts, Gamma_b -> 0 and Gamma_a
// tends to the whole-sample Gamma, which is what d + 1, eps = 0 gives. The computation is
// zoh_kernel.h's, the one that identification's dual-number fit runs as well.
#pragma once

#include <Eigen/Core>
#include <complex>

#include "identune/analysis/transfer_function.h"

namespace identune::analysis {

class SampledPlant {
 public:
  /// @param g   the continuous plant, deadtime included
  /// @param Ts  sample time [s], finite and > 0
  /// @throws identune::InvalidInput if Ts is not finite and positive, or the deadtime
  ///         exceeds 10^7 samples (a unit mistake, and a delay line that would not fit).
  SampledPlant(const TransferFunction& g, double Ts);

  double Ts() const { return Ts_; }
  /// d: whole samples of deadtime.
  int delay_samples() const { return delay_samples_; }
  /// eps: the fraction of a sample left over [s], 0 <= eps < Ts.
  double fractional_delay_s() const { return fractional_delay_s_; }
  /// Number of states n (the order of den(s)).
  int state_dimension() const { return static_cast<int>(Phi_.rows()); }

  const Eigen::MatrixXd& Phi() const { return Phi_; }
  const Eigen::VectorXd& Gamma_a() const { return Gamma_a_; }
  const Eigen::VectorXd& Gamma_b() const { return Gamma_b_; }
  const Eigen::RowVectorXd& C() const { return C_; }
  double D() const { return D_; }

  /// The pulse transfer function at a complex z, delay included:
  ///   G(z) = [C (zI - Phi)^-1 (Gamma_a z^-1 + Gamma_b) + D z^-(eps > 0)] z^-d.
  /// On the unit circle, z = e^(j w Ts), it is the sampled plant's frequency response.
  std::complex<double> Evaluate(std::complex<double> z) const;

 private:
  double Ts_;
  int delay_samples_;
  double fractional_delay_s_;
  Eigen::MatrixXd Phi_;
  Eigen::VectorXd Gamma_a_;
  Eigen::VectorXd Gamma_b_;
  Eigen::RowVectorXd C_;
  double D_;
};

}  // namespace identune::analysis
