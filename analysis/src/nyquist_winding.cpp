#include "identune/analysis/nyquist_winding.h"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>

#include "identune/analysis/error.h"
#include "identune/analysis/transfer_function.h"

namespace identune::analysis {
namespace {
constexpr double kPi = std::numbers::pi;
}  // namespace

PolynomialRoots FindRoots(const std::vector<double>& descending) {
  PolynomialRoots roots;
  std::vector<double> p = descending;
  while (p.size() > 1 && p.back() == 0.0) {
    p.pop_back();
    ++roots.at_origin;
  }
  if (p.size() <= 1) return roots;
  double scale = 1.0;
  for (const double c : descending) scale = std::max(scale, std::abs(c));
  for (const auto& r : TransferFunction({1.0}, p).Poles()) {
    if (std::abs(r) <= 1e-12 * scale) {
      ++roots.at_origin;
    } else {
      roots.others.push_back(r);
    }
  }
  return roots;
}

OpenLoopPoles ContinuousOpenLoopPoles(const PolynomialRoots& zeros,
                                      const PolynomialRoots& poles_of_loop) {
  OpenLoopPoles poles;
  poles.origin_poles = poles_of_loop.at_origin;
  poles.origin_zeros = zeros.at_origin;
  for (const auto& r : poles_of_loop.others) {
    if (std::abs(r.real()) <= 1e-12 * std::abs(r)) {
      throw InvalidInput(fmt::format(
          "open-loop pole {}{:+}j on the imaginary axis: only poles at s = 0 are supported",
          r.real(), r.imag()));
    }
    poles.unstable += r.real() > 0.0 ? 1 : 0;
  }
  return poles;
}

OpenLoopPoles SampledOpenLoopPoles(const SampledPlant& plant) {
  OpenLoopPoles poles;
  if (plant.state_dimension() == 0) return poles;
  const Eigen::VectorXcd eigenvalues = plant.Phi().eigenvalues();
  for (Eigen::Index i = 0; i < eigenvalues.size(); ++i) {
    const std::complex<double> p = eigenvalues(i);
    if (std::abs(p - 1.0) < 1e-9) {
      ++poles.origin_poles;
    } else if (std::abs(std::abs(p) - 1.0) < 1e-12) {
      throw InvalidInput("open-loop pole on the unit circle other than z = 1");
    } else if (std::abs(p) > 1.0) {
      ++poles.unstable;
    }
  }
  return poles;
}

int ClockwiseEncirclements(std::complex<double> loop_at_first, double first_rad_per_s,
                           int integrators, double turn,
                           std::complex<double> return_difference_at_last) {
  // The phase of 1 + L at w -> 0+ (see the header), then the turn up to the first point.
  double start = 0.0;
  if (integrators > 0) {
    const double k0_sign =
        (loop_at_first * std::pow(std::complex<double>(0.0, first_rad_per_s), integrators)).real();
    start = -integrators * kPi / 2.0 - (k0_sign < 0.0 ? kPi : 0.0);
  } else if (integrators == 0) {
    start = std::arg(1.0 + loop_at_first);
  }
  double lead_in = std::arg(1.0 + loop_at_first) - start;
  lead_in -= 2.0 * kPi * std::round(lead_in / (2.0 * kPi));
  const double total = lead_in + turn;
  const double winding =
      (2.0 * total + std::arg(std::conj(return_difference_at_last) / return_difference_at_last) -
       kPi * std::max(integrators, 0)) /
      (2.0 * kPi);
  return -static_cast<int>(std::lround(winding));
}

}  // namespace identune::analysis
