// The refined PID as a self-contained C99 header for controller firmware: the discrete
// algorithm of refined_pid.h, line for line, with the coefficients as constants. What the
// firmware runs is what identune simulated and analysed: in double, u[k] is bit-identical
// to RefinedPid::Step (the exporting test closes the loop in C and compares); in float it
// differs only by float rounding.
//
//   HeaderOptions options;                     // float, prefix "identune"
//   options.provenance = {"model: ...", ...};  // the comment block's lines
//   std::string text = FormatCHeader(Discretize(gains, Ts), options);
//
// The header needs only <float.h> (absent limits are -FLT_MAX/FLT_MAX or the DBL_ ones) and
// compiles warning-free as C99 and C++ under -Wall -Wextra -Wpedantic -Wconversion. Every
// coefficient is printed in the shortest form that reads back to the same value of the
// chosen type. For bit-identical rounding the firmware must not contract a*b+c into fused
// multiply-adds (GCC/Clang: -ffp-contract=off), as identune's own build does not.
//
// With a compensator (HeaderOptions::compensator, for a plant with a dead zone or input
// offset) the coefficient struct carries u0, lower, upper, w as well, and the step applies
// input_compensator.h's Compensate between the PID's output and the clamp, the limits being
// on the applied voltage, exactly as the simulation and the tuner's cost do.
//
// With a measurement filter (coefficients.filter_order 1 or 2: PidGains::WithFilter) the
// coefficient struct carries f0, f2 as well (f2 = 0 for order 1) and the state y_prev2;
// the step first filters the measurement, yf = y_prev + f0 (y - y_prev) + f2 (y_prev2 -
// y_prev), as RefinedPid::Step does (same operations, same order), runs the PID on yf, and
// keeps yf's last two values in y_prev and y_prev2; reset sets both to y0 (the filter at
// rest on y0). The increment form passes a constant y exactly in float as in double (the
// sum form f0 y + f1 y_prev + f2 y_prev2 leaves the steady state off y by rounding, by
// up to eps (3 p^2 + sqrt(2) p) for order 2: 2e-3 at Tf = 100 Ts in float). The comment
// block names F(s), its backward-Euler discretisation s -> (1 - z^-1)/Ts and the
// coefficients' formulas in p = Tf/Ts; Tf itself is not among the coefficients (give it in
// HeaderOptions::provenance). Without a filter (order 0) none of this appears.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "identune/design/input_compensator.h"
#include "identune/design/refined_pid.h"

namespace identune::design {

enum class RealType { kFloat, kDouble };

struct HeaderOptions {
  RealType type = RealType::kFloat;
  /// Identifier prefix: [A-Za-z_][A-Za-z0-9_]*; "motor1" gives motor1_pid_step and
  /// MOTOR1_PID_COEFFS.
  std::string prefix = "identune";
  /// Lines of the comment block at the top (where the numbers came from).
  std::vector<std::string> provenance;
  /// The dead-zone compensator the controller applies before its limits; none: u = clamp(c).
  std::optional<InputCompensator> compensator;
};

/// @throws identune::InvalidInput for an invalid prefix, an invalid compensator
///         (InputCompensator::IsValid), a filter order other than 0, 1, 2 or a coefficient
///         that is not finite or does not fit the chosen type.
std::string FormatCHeader(const PidCoefficients& coefficients, const HeaderOptions& options);

/// The value as the header writes it: shortest round-trip decimal of the value rounded to
/// `type` (with an f suffix for float), or the FLT_MAX/DBL_MAX names for infinite limits.
std::string FormatCLiteral(double value, RealType type);

}  // namespace identune::design
