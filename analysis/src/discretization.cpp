#include "identune/analysis/discretization.h"

#include <fmt/format.h>

#include <Eigen/LU>
#include <cmath>
#include <cstddef>
#include <vector>

#include "identune/analysis/error.h"
#include "identune/analysis/state_space.h"
#include "identune/analysis/zoh_kernel.h"

namespace identune::analysis {
namespace {

constexpr double kMaxDelaySamples = 1e7;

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
  fractional_delay_s_ = SplitDelay(g.delay_s(), Ts).fraction_s;

  // Phi and the Gammas depend on the monic denominator alone (zoh_kernel.h, the one
  // definition that the fit's dual-number simulation runs too); the numerator gives C, D.
  const StateSpace ss = Realize(g);
  C_ = ss.C;
  D_ = ss.D;
  const int n = g.order();
  const auto size = static_cast<std::size_t>(n);
  const std::vector<double> a(g.den().begin() + 1, g.den().end());
  std::vector<double> work(static_cast<std::size_t>(internal::DiscretizeWorkspaceSize(n)));
  std::vector<double> scale(size + 1), phi(size * size), gamma_a(size), gamma_b(size);
  delay_samples_ =
      internal::DiscretizeCanonical(n, a.data(), g.delay_s(), Ts, work.data(), scale.data(),
                                    phi.data(), gamma_a.data(), gamma_b.data());
  Phi_ = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      phi.data(), n, n);
  Gamma_a_ = Eigen::Map<const Eigen::VectorXd>(gamma_a.data(), n);
  Gamma_b_ = Eigen::Map<const Eigen::VectorXd>(gamma_b.data(), n);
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
