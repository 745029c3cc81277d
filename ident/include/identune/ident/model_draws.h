// Models drawn from a fit's parameter uncertainty, for a controller that must hold for the
// plants the data cannot tell apart (tune --robust-samples).
//
// The fitted parameters are taken as jointly normal, N(value, covariance), the covariance
// being ProcessFit::covariance (the fit's, carried over to the reported parameters by the
// delta method). A draw is value + L z with L L^T = covariance (Cholesky) and z standard
// normal, so correlated parameters stay correlated: a third-order fit's b0 and a0, for
// instance, move together and keep the static gain b0/a0 nearly fixed, where independent
// draws of each would scatter it widely.
//
//   const FittedParameters fitted{fit.model->structure(), fit.parameters, fit.covariance};
//   analysis::Random random(seed);
//   const ModelDraws draws = DrawModels(fitted, 20, random);
//
// Every structure of process_structure.h draws; an integrating model's input offset u0 is
// drawn with the rest and carried in the model's input() map.
//
// A draw outside the model class (tau <= 0, a negative deadtime, an unstable denominator:
// the same class the fit's transforms keep it in, model_structures.h) is rejected and drawn
// again, up to kMaxAttemptsPerDraw times; the draws are therefore from the normal
// distribution truncated to the class. The same generator state gives the same models.
#pragma once

#include <string>
#include <vector>

#include "identune/analysis/process_model.h"
#include "identune/analysis/process_structure.h"
#include "identune/analysis/random.h"
#include "identune/ident/process_fit.h"

namespace identune::ident {

/// A fitted model's parameters with their joint uncertainty.
struct FittedParameters {
  /// Which of the nine structures (process_structure.h).
  analysis::ProcessStructure structure{};
  /// The structure's parameters by name (ProcessFit::parameters: P1D K, tau, delay_s; P2D
  /// b0, a1, a0, delay_s; ...; P1DI K, tau, delay_s, u0), in any order; other names are
  /// ignored.
  std::vector<Parameter> parameters;
  /// Covariance of `parameters`, in their order, symmetric and positive semi-definite.
  /// Empty: the parameters are drawn independently, each from its stddev (absent: fixed).
  std::vector<std::vector<double>> covariance;
};

struct ModelDraws {
  std::vector<analysis::ProcessModel> models;  ///< at most the number asked for
  int rejected = 0;  ///< draws outside the model class, drawn again
  int missing = 0;   ///< draws given up after kMaxAttemptsPerDraw rejections
};

/// Rejections after which one draw is given up (it is then missing from the models).
inline constexpr int kMaxAttemptsPerDraw = 100;

/// `count` models from N(value, covariance) restricted to the model class.
/// @throws identune::InvalidInput for an invalid structure (ProcessStructure::IsValid's
///   message), a parameter of the structure
///   missing, a negative count, or a covariance that is not square over `parameters`,
///   not finite, not symmetric or not positive semi-definite.
ModelDraws DrawModels(const FittedParameters& fitted, int count, analysis::Random& random);

}  // namespace identune::ident
