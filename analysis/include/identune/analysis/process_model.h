// The process models identune fits to recorded data: low-order transfer functions with an
// input deadtime, in the nine structures of process_structure.h (MATLAB's idproc codes),
// behind an input characteristic (input_map.h):
//
//   P1D   K e^(-theta s) / (tau s + 1)
//   P2D   b0 e^(-theta s) / (s^2 + a1 s + a0)                 (the paper's Eq. 19 form)
//   P3D   b0 e^(-theta s) / (s^3 + a2 s^2 + a1 s + a0)
//   P1DZ  K (Tz s + 1) e^(-theta s) / (tau s + 1)             (biproper: direct feedthrough)
//   P2DZ  (b1 s + b0) e^(-theta s) / (s^2 + a1 s + a0)
//   P3DZ  (b1 s + b0) e^(-theta s) / (s^3 + a2 s^2 + a1 s + a0)
//   P0DI  K e^(-theta s) / s
//   P1DI  K e^(-theta s) / (s (tau s + 1))
//   P2DI  b0 e^(-theta s) / (s (s^2 + a1 s + a0))
//
// The linear part is driven by v = InputMap(u) (input()): v = u - u0 for the integrating
// models, whose input offset u0 is the input at which they hold still; the identity
// otherwise (a later dead zone slots in there too). ToTransferFunction() is the linear
// part alone, from v to y, integrator and zero included.
//
//   const auto paper = ProcessModel::SecondOrder(1778, 81.15, 1813, 0.0188);  // Eq. 19
//   TransferFunction g = paper.ToTransferFunction();
//   double K = *paper.StaticGain();                                          // 0.9807
//   const auto drive = ProcessModel::FirstOrderIntegrating(0.8, 0.05, 0.01)
//                          .WithInput(InputMap{0.3});                      // v = u - 0.3
//
// Orders 2 and 3 cover under- and over-damped plants alike (any real a_i); a zero may lie
// in either half plane (Tz, b1 any real). The structure itself does not demand stability;
// the fitting code only returns stable lags.
#pragma once

#include <optional>
#include <vector>

#include "identune/analysis/input_map.h"
#include "identune/analysis/process_structure.h"
#include "identune/analysis/transfer_function.h"

namespace identune::analysis {

class ProcessModel {
 public:
  /// P1D: K e^(-theta s)/(tau s + 1). @throws identune::InvalidInput unless K is finite,
  /// tau > 0 [s] and theta >= 0 [s].
  static ProcessModel FirstOrder(double K, double tau, double theta);
  /// P2D: b0 e^(-theta s)/(s^2 + a1 s + a0). @throws identune::InvalidInput unless all are
  /// finite, b0 != 0 and theta >= 0 [s].
  static ProcessModel SecondOrder(double b0, double a1, double a0, double theta);
  /// P3D: b0 e^(-theta s)/(s^3 + a2 s^2 + a1 s + a0); same rules as SecondOrder.
  static ProcessModel ThirdOrder(double b0, double a2, double a1, double a0, double theta);
  /// P1DZ: K (Tz s + 1) e^(-theta s)/(tau s + 1), Tz [s] any finite value (Tz < 0: a zero
  /// in the right half plane). Same rules as FirstOrder.
  static ProcessModel FirstOrderWithZero(double K, double Tz, double tau, double theta);
  /// P2DZ: (b1 s + b0) e^(-theta s)/(s^2 + a1 s + a0). Same rules as SecondOrder (b1 any
  /// finite value).
  static ProcessModel SecondOrderWithZero(double b1, double b0, double a1, double a0,
                                          double theta);
  /// P3DZ: (b1 s + b0) e^(-theta s)/(s^3 + a2 s^2 + a1 s + a0). Same rules as SecondOrder.
  static ProcessModel ThirdOrderWithZero(double b1, double b0, double a2, double a1, double a0,
                                         double theta);
  /// P0DI: K e^(-theta s)/s, K [output unit/(input unit s)] finite and != 0, theta >= 0.
  static ProcessModel Integrating(double K, double theta);
  /// P1DI: K e^(-theta s)/(s (tau s + 1)); K finite and != 0, tau > 0, theta >= 0.
  static ProcessModel FirstOrderIntegrating(double K, double tau, double theta);
  /// P2DI: b0 e^(-theta s)/(s (s^2 + a1 s + a0)); same rules as SecondOrder.
  static ProcessModel SecondOrderIntegrating(double b0, double a1, double a0, double theta);

  /// Recognises a transfer function of one of the three all-pole structures P1D, P2D, P3D
  /// (after normalisation: constant numerator, denominator degree 1, 2 or 3; order 1 also
  /// needs den(0) != 0 and a positive time constant). @throws identune::InvalidInput saying
  /// which rule fails.
  static ProcessModel FromTransferFunction(const TransferFunction& g);
  /// The transfer function read as `structure` (any of the nine): the numerator degree 0
  /// (1 with a zero; its leading coefficient may be 0), the denominator degree
  /// structure.denominator_degree(), with den(0) = 0 exactly for an integrator. The input
  /// map is the identity. @throws identune::InvalidInput for an invalid structure or a
  /// transfer function not of it, saying which rule fails.
  static ProcessModel FromTransferFunction(const TransferFunction& g, ProcessStructure structure);

  /// The same model behind another input characteristic. @throws identune::InvalidInput
  /// when `input` is not valid (InputMap::IsValid).
  ProcessModel WithInput(const InputMap& input) const;

  /// Which of the nine structures.
  ProcessStructure structure() const { return structure_; }
  /// The number in the code: 0..3 (structure().order(); P1DI has order 1).
  int order() const { return structure_.order(); }
  /// Deadtime theta [s].
  double theta() const { return theta_; }
  /// P1D, P1DZ, P0DI, P1DI: K; the others: b0.
  double numerator_gain() const { return numerator_gain_; }
  /// P1D, P1DZ, P1DI: tau [s]; std::nullopt for the others.
  std::optional<double> tau() const;
  /// P1DZ: Tz [s]; std::nullopt for the others.
  std::optional<double> Tz() const;
  /// Numerator of ToTransferFunction() in descending powers: {b1, b0} with a zero
  /// (P1DZ: {K Tz/tau, K/tau}), {b0} otherwise (P1D: {K/tau}, P1DI: {K/tau}, P0DI: {K}).
  const std::vector<double>& num() const { return num_; }
  /// Monic denominator of ToTransferFunction() in descending powers: P1D {1, 1/tau}, P2D
  /// {1, a1, a0}, P3D {1, a2, a1, a0} (the same with a zero); with the integrator's factor s
  /// (P0DI {1, 0}, P1DI {1, 1/tau, 0}, P2DI {1, a1, a0, 0}).
  const std::vector<double>& den() const { return den_; }
  /// The pole at the origin ("I").
  bool integrating() const { return structure_.integrator; }
  /// The input characteristic v = InputMap(u) in front of the linear part.
  const InputMap& input() const { return input_; }
  /// Static gain G(0) of the linear part; std::nullopt for an integrating model (a0 = 0).
  std::optional<double> StaticGain() const;

  /// The linear part, from v to y: num()/den() e^(-theta s).
  TransferFunction ToTransferFunction() const;

 private:
  ProcessModel(ProcessStructure structure, double numerator_gain, std::vector<double> num,
               std::vector<double> den, double theta);

  ProcessStructure structure_;
  double numerator_gain_;    // K for the first-order forms and P0DI, b0 otherwise
  std::vector<double> num_;  // of the transfer function
  std::vector<double> den_;  // monic, integrator included
  double theta_;
  InputMap input_;
};

}  // namespace identune::analysis
