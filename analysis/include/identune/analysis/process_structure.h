// The process-model structures, named by MATLAB's process-model (idproc) type codes, which
// this field knows: "P" + the number of poles + "D" (deadtime, always estimated) + "Z" (one
// zero) + "I" (an integrator, a pole at the origin besides the counted ones).
//
//   P1D, P2D, P3D     K e^(-theta s)/(tau s + 1), b0 e^(-theta s)/(s^2 + a1 s + a0), ...
//   P1DZ, P2DZ, P3DZ  numerator b1 s + b0 (order 1: K (1 + Tz s)/(1 + tau s) e^(-theta s))
//   P0DI, P1DI, P2DI  K e^(-theta s)/s, K e^(-theta s)/(s (tau s + 1)),
//                     b0 e^(-theta s)/(s (s^2 + a1 s + a0))
//
// A structure is only the linear part's form; the input characteristic in front of it (an
// input offset, a dead zone) is input_map.h.
//
//   const auto s = ProcessStructure::Parse("P2DZ");   // {2, zero, no integrator}
//   s->Code();                                        // "P2DZ"
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace identune::analysis {

struct ProcessStructure {
  int poles = 2;            ///< the number in the code: lags besides the integrator, 0..3
  bool zero = false;        ///< "Z": numerator b1 s + b0
  bool integrator = false;  ///< "I": an extra pole at the origin

  /// "P2DZ" etc.
  std::string Code() const;
  /// The structure of a code (exact, upper case), or std::nullopt when it names none of
  /// the nine (a zero and an integrator together, P0D, P4D, ... are not structures).
  static std::optional<ProcessStructure> Parse(std::string_view code);
  /// One of the nine structures of the header.
  bool IsValid(std::string* why) const;
  /// The number in the code ("order" in models.json: P1DI has order 1).
  int order() const { return poles; }
  /// Degree of the linear part's denominator: the poles plus the integrator.
  int denominator_degree() const { return poles + (integrator ? 1 : 0); }
  /// The simpler structure a fit of this one starts from (one pole fewer, or the same poles
  /// without the zero): P2D and P1DZ from P1D, P3D and P2DZ from P2D, P3DZ from P3D, P1DI
  /// from P0DI, P2DI from P1DI; none for P1D and P0DI (started by the deadtime scan).
  std::optional<ProcessStructure> Seed() const;

  friend bool operator==(const ProcessStructure&, const ProcessStructure&) = default;
};

/// The nine structures, simplest first within each family: P1D, P2D, P3D, P1DZ, P2DZ,
/// P3DZ, P0DI, P1DI, P2DI.
std::span<const ProcessStructure> AllProcessStructures();

}  // namespace identune::analysis
