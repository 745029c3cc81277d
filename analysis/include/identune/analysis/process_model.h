// The three process-model structures identune fits to recorded data: low-order transfer
// functions with an input deadtime and a constant numerator,
//
//   order 1:  K e^(-theta s) / (tau s + 1)
//   order 2:  b0 e^(-theta s) / (s^2 + a1 s + a0)          (the paper's Eq. 19 form)
//   order 3:  b0 e^(-theta s) / (s^3 + a2 s^2 + a1 s + a0)
//
// A ProcessModel names its parameters the way engineers read them and converts to and
// from the general TransferFunction.
//
//   const auto paper = ProcessModel::SecondOrder(1778, 81.15, 1813, 0.0188);  // Eq. 19
//   TransferFunction g = paper.ToTransferFunction();
//   double K = *paper.StaticGain();                                          // 0.9807
//
// Orders 2 and 3 cover under- and over-damped plants alike (any real a_i). The structure
// itself does not demand stability; the fitting code only returns stable models.
#pragma once

#include <optional>
#include <vector>

#include "identune/analysis/transfer_function.h"

namespace identune::analysis {

class ProcessModel {
 public:
  /// K e^(-theta s)/(tau s + 1). @throws identune::InvalidInput unless K is finite,
  /// tau > 0 [s] and theta >= 0 [s].
  static ProcessModel FirstOrder(double K, double tau, double theta);
  /// b0 e^(-theta s)/(s^2 + a1 s + a0). @throws identune::InvalidInput unless all are
  /// finite, b0 != 0 and theta >= 0 [s].
  static ProcessModel SecondOrder(double b0, double a1, double a0, double theta);
  /// b0 e^(-theta s)/(s^3 + a2 s^2 + a1 s + a0); same rules as SecondOrder.
  static ProcessModel ThirdOrder(double b0, double a2, double a1, double a0, double theta);

  /// Recognises a transfer function of one of the three structures (after normalisation:
  /// constant numerator, denominator degree 1, 2 or 3; order 1 also needs den(0) != 0 and
  /// a positive time constant). @throws identune::InvalidInput saying which rule fails.
  static ProcessModel FromTransferFunction(const TransferFunction& g);

  /// 1, 2 or 3.
  int order() const { return static_cast<int>(den_.size()) - 1; }
  /// Deadtime theta [s].
  double theta() const { return theta_; }
  /// Order 1: K; orders 2, 3: b0.
  double numerator_gain() const { return numerator_gain_; }
  /// Order 1: tau [s]; std::nullopt for orders 2 and 3.
  std::optional<double> tau() const;
  /// Monic denominator in descending powers: order 1 {1, 1/tau}, order 2 {1, a1, a0},
  /// order 3 {1, a2, a1, a0}.
  const std::vector<double>& den() const { return den_; }
  /// Static gain G(0); std::nullopt when a0 = 0 (integrating plant).
  std::optional<double> StaticGain() const;

  TransferFunction ToTransferFunction() const;

 private:
  ProcessModel(double numerator_gain, std::vector<double> den, double theta);

  double numerator_gain_;    // K for order 1, b0 otherwise
  std::vector<double> den_;  // monic
  double theta_;
};

}  // namespace identune::analysis
