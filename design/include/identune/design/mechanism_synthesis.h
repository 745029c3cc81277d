// Dimensional synthesis of the ball-screw mechanism (mechanism.h), the paper's Section
// III: choose r1..r6 (and optionally gamma) so that the screw turns at the specified
// speeds at the specified input angles,
//
//   minimise  sum_i (phi_dot(q_i) - s_i)^2          (Eq. 4)
//   subject to  lower <= r <= upper                 (Eq. 5; defaults Eq. 18)
//
// by Ceres (bounded least squares, Jacobians by automatic differentiation through the
// exact kinematics) from several starts drawn uniformly inside the bounds. A candidate that
// cannot be assembled at a target angle is rejected by the solver (the step is refused),
// and a result is accepted only if it assembles over the whole revolution: infeasible
// linkages are never silently evaluated.
//
//   SynthesisOptions options;                  // Eq. 18 bounds, 32 starts, seed 1
//   const SynthesisResult r = SynthesizeMechanism(targets, options);
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "identune/design/mechanism.h"

namespace identune::design {

struct SpeedTarget {
  double q_rad = 0.0;
  double screw_rpm = 0.0;  ///< at the options' input speed
};

struct DimensionBounds {
  double lower = 0.0, upper = 0.0;
};

struct SynthesisOptions {
  /// r1..r6 (Eq. 18 by default).
  std::array<DimensionBounds, 6> bounds = {
      {{5, 30}, {50, 60}, {85, 100}, {60, 70}, {175, 200}, {20, 50}}};
  /// Optimise gamma within these bounds; unset: gamma is fixed at `gamma_rad`.
  std::optional<DimensionBounds> gamma_bounds;
  double gamma_rad = 0.0;
  double pitch_mm = 10.0;
  double input_rpm = 60.0;  ///< input speed of the targets
  bool other_branch = false;
  int starts = 32;
  std::uint64_t seed = 1;

  bool IsValid(std::string* why) const;
};

struct SynthesisResult {
  bool found = false;
  std::string message;  ///< when nothing feasible was found
  MechanismDimensions dimensions;
  double sum_squared_rpm = 0.0;            ///< Eq. 4 at the optimum [rpm^2]
  double max_relative_error = 0.0;         ///< max_i |phi_dot - s_i| / |s_i|
  std::vector<std::string> active_bounds;  ///< e.g. "r3 at its lower bound 85"
  AssemblyCheck assembly;
  int feasible_starts = 0;
};

/// @throws identune::InvalidInput for invalid options or fewer targets than unknowns.
SynthesisResult SynthesizeMechanism(const std::vector<SpeedTarget>& targets,
                                    const SynthesisOptions& options);

}  // namespace identune::design
