// A continuous-time rational transfer function with an exact input deadtime,
//
//   G(s) = num(s) / den(s) * e^(-theta s),
//
// the plant description every other part of identune works with (the paper's identified
// servo model, Eq. 19, is one). The deadtime is kept as a number, never replaced by a
// rational approximation: frequency responses use e^(-j w theta) and simulations use the
// exact fractional-delay zero-order hold of discretization.h.
//
//   const TransferFunction g({1778}, {1, 81.15, 1813}, 0.0188);   // Eq. 19
//   std::complex<double> g_at_10 = g.Evaluate({0.0, 10.0});       // G(j 10)
//
// Coefficients are in descending powers of s. The stored form is normalised: leading
// zeros of the numerator are removed and both polynomials are divided by the leading
// denominator coefficient, so den(s) is monic. Immutable after construction.
#pragma once

#include <complex>
#include <optional>
#include <vector>

namespace identune::analysis {

class TransferFunction {
 public:
  /// @param numerator   coefficients in descending powers of s, all finite, not all zero
  /// @param denominator coefficients in descending powers of s, all finite, leading one
  ///                    non-zero, degree >= degree of the numerator (proper)
  /// @param delay_s     input deadtime theta [s], finite and >= 0
  /// @throws identune::InvalidInput naming the rule broken, e.g.
  ///         "denominator leading coefficient is 0", "improper: numerator degree 3 exceeds
  ///         denominator degree 2", "deadtime -0.1 s is negative".
  TransferFunction(std::vector<double> numerator, std::vector<double> denominator,
                   double delay_s = 0.0);

  /// Normalised numerator (no leading zeros), descending powers of s.
  const std::vector<double>& num() const { return num_; }
  /// Normalised monic denominator, descending powers of s.
  const std::vector<double>& den() const { return den_; }
  /// Deadtime theta [s].
  double delay_s() const { return delay_s_; }
  /// Degree of den(s), the number of poles (the state dimension of a realisation).
  int order() const { return static_cast<int>(den_.size()) - 1; }
  /// True when the numerator has the same degree as the denominator (direct feedthrough).
  bool is_biproper() const { return num_.size() == den_.size(); }

  /// G(s) at a complex s, delay included. At a pole the result is infinite or NaN; use
  /// frequency_response.h for responses along the imaginary axis.
  std::complex<double> Evaluate(std::complex<double> s) const;

  /// G(0) = num(0)/den(0); std::nullopt when den(0) = 0 (integrating plant).
  std::optional<double> StaticGain() const;

  /// Roots of num(s) [rad/s], as Poles() does for den(s).
  std::vector<std::complex<double>> Zeros() const;

  /// Roots of den(s) [rad/s], from the eigenvalues of its companion matrix; complex
  /// conjugate pairs appear as both members. Empty for a static gain.
  std::vector<std::complex<double>> Poles() const;

 private:
  std::vector<double> num_;
  std::vector<double> den_;
  double delay_s_;
};

/// G1(s) G2(s): the series connection, deadtimes added.
TransferFunction Series(const TransferFunction& first, const TransferFunction& second);

/// Value of a real polynomial (descending powers) at a complex point, by Horner's rule.
std::complex<double> EvaluatePolynomial(const std::vector<double>& coefficients,
                                        std::complex<double> s);

}  // namespace identune::analysis
