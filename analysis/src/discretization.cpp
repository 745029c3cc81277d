#include "identune/analysis/discretization.h"

#include <fmt/format.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

#include "identune/analysis/error.h"
#include "identune/analysis/state_space.h"
#include "identune/analysis/zoh_kernel.h"

namespace identune::analysis {
namespace {

constexpr double kMaxDelaySamples = 1e7;

// e^(M t) of the block matrix M = [[A, B], [0, 0]] gives e^(A t) (top left) and
// int_0^t e^(A s) ds B (top right).
struct HoldIntegrals {
  Eigen::MatrixXd exp_At;
  Eigen::VectorXd integral_B;
};

HoldIntegrals Integrate(const Eigen::MatrixXd& A, const Eigen::VectorXd& B, double t) {
  const Eigen::Index n = A.rows();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + 1, n + 1);
  M.topLeftCorner(n, n) = A * t;
  M.topRightCorner(n, 1) = B * t;
  const Eigen::MatrixXd E = M.exp();
  return {E.topLeftCorner(n, n), E.topRightCorner(n, 1)};
}

}  // namespace

SampledPlant::SampledPlant(const TransferFunction& g, double Ts) : Ts_(Ts) {
  if (!std::isfinite(Ts) || Ts <= 0.0) {
    throw InvalidInput(fmt::format("sample time Ts {} s is not positive", Ts));
  }
  const double delay_in_samples = g.delay_s() / Ts;
  if (delay_in_samples > kMaxDelaySamples) {
    throw InvalidInput(
        fmt::format("deadtime {} s is {:.3g} samples of Ts {} s; at most {:g} are supported",
                    g.delay_s(), delay_in_samples, Ts, kMaxDelaySamples));
  }
  const DelaySplit split = SplitDelay(g.delay_s(), Ts);
  delay_samples_ = split.delay_samples;
  fractional_delay_s_ = split.fraction_s;

  const StateSpace ss = Realise(g);
  C_ = ss.C;
  D_ = ss.D;
  const Eigen::MatrixXd& A = ss.A;
  const Eigen::VectorXd& B = ss.B;

  const HoldIntegrals late = Integrate(A, B, Ts - fractional_delay_s_);
  const HoldIntegrals early = Integrate(A, B, fractional_delay_s_);
  Phi_ = late.exp_At * early.exp_At;
  Gamma_b_ = late.integral_B;
  Gamma_a_ = late.exp_At * early.integral_B;
}

std::complex<double> SampledPlant::Evaluate(std::complex<double> z) const {
  const Eigen::Index n = state_dimension();
  const std::complex<double> z_inverse = 1.0 / z;
  std::complex<double> value = D_ * (fractional_delay_s_ > 0.0 ? z_inverse : 1.0);
  if (n > 0) {
    const Eigen::MatrixXcd M =
        z * Eigen::MatrixXcd::Identity(n, n) - Phi_.cast<std::complex<double>>();
    const Eigen::VectorXcd g =
        Gamma_a_.cast<std::complex<double>>() * z_inverse + Gamma_b_.cast<std::complex<double>>();
    const Eigen::VectorXcd x = M.partialPivLu().solve(g);
    value += (C_.cast<std::complex<double>>() * x)(0);
  }
  return value * std::pow(z_inverse, delay_samples_);
}

}  // namespace identune::analysis
