#include "identune/analysis/transfer_function.h"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstddef>
#include <utility>

#include "identune/analysis/error.h"

namespace identune::analysis {
namespace {

void RequireFinite(const std::vector<double>& coefficients, const char* which) {
  for (std::size_t i = 0; i < coefficients.size(); ++i) {
    if (!std::isfinite(coefficients[i])) {
      throw InvalidInput(
          fmt::format("{} coefficient {} is {}, not a finite number", which, i, coefficients[i]));
    }
  }
}

}  // namespace

TransferFunction::TransferFunction(std::vector<double> numerator, std::vector<double> denominator,
                                   double delay_s)
    : num_(std::move(numerator)), den_(std::move(denominator)), delay_s_(delay_s) {
  if (den_.empty()) throw InvalidInput("denominator has no coefficients");
  if (num_.empty()) throw InvalidInput("numerator has no coefficients");
  RequireFinite(num_, "numerator");
  RequireFinite(den_, "denominator");
  if (den_.front() == 0.0) throw InvalidInput("denominator leading coefficient is 0");
  if (!std::isfinite(delay_s_)) throw InvalidInput("deadtime is not a finite number");
  if (delay_s_ < 0.0) throw InvalidInput(fmt::format("deadtime {} s is negative", delay_s_));

  std::size_t first_nonzero = 0;
  while (first_nonzero < num_.size() && num_[first_nonzero] == 0.0) ++first_nonzero;
  if (first_nonzero == num_.size()) throw InvalidInput("numerator is identically zero");
  num_.erase(num_.begin(), num_.begin() + static_cast<std::ptrdiff_t>(first_nonzero));
  if (num_.size() > den_.size()) {
    throw InvalidInput(fmt::format("improper: numerator degree {} exceeds denominator degree {}",
                                   num_.size() - 1, den_.size() - 1));
  }
  const double lead = den_.front();
  for (double& c : num_) c /= lead;
  for (double& c : den_) c /= lead;
}

std::complex<double> EvaluatePolynomial(const std::vector<double>& coefficients,
                                        std::complex<double> s) {
  std::complex<double> value = 0.0;
  for (const double c : coefficients) value = value * s + c;
  return value;
}

std::complex<double> TransferFunction::Evaluate(std::complex<double> s) const {
  return EvaluatePolynomial(num_, s) / EvaluatePolynomial(den_, s) * std::exp(-delay_s_ * s);
}

std::optional<double> TransferFunction::StaticGain() const {
  const double den0 = den_.back();
  if (den0 == 0.0) return std::nullopt;
  return num_.back() / den0;
}

namespace {

// Roots of a polynomial (descending powers, leading coefficient != 0) from the eigenvalues
// of its companion matrix.
std::vector<std::complex<double>> Roots(const std::vector<double>& p) {
  const int n = static_cast<int>(p.size()) - 1;
  if (n <= 0) return {};
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    companion(0, i) = -p[static_cast<std::size_t>(i) + 1] / p.front();
    if (i + 1 < n) companion(i + 1, i) = 1.0;
  }
  const Eigen::EigenSolver<Eigen::MatrixXd> solver(companion, /*computeEigenvectors=*/false);
  const Eigen::VectorXcd& values = solver.eigenvalues();
  return {values.data(), values.data() + values.size()};
}

std::vector<double> Convolve(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> c(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t j = 0; j < b.size(); ++j) c[i + j] += a[i] * b[j];
  }
  return c;
}

}  // namespace

std::vector<std::complex<double>> TransferFunction::Poles() const { return Roots(den_); }

std::vector<std::complex<double>> TransferFunction::Zeros() const { return Roots(num_); }

TransferFunction Series(const TransferFunction& first, const TransferFunction& second) {
  return TransferFunction(Convolve(first.num(), second.num()), Convolve(first.den(), second.den()),
                          first.delay_s() + second.delay_s());
}

}  // namespace identune::analysis
