#include "identune/ident/model_draws.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string_view>

#include "identune/analysis/error.h"
#include "model_structures.h"

namespace identune::ident {
namespace {

// Relative tolerance of the symmetry and semi-definiteness checks (rounding in the delta
// method's J C J^T leaves a few ulps of asymmetry).
constexpr double kSymmetryTolerance = 1e-9;

// A lower-triangular L with L L^T = C: Cholesky where C is positive definite; for a
// singular (semi-definite) C the symmetric square root V diag(sqrt(lambda)) V^T.
Eigen::MatrixXd Factor(const Eigen::MatrixXd& covariance) {
  const Eigen::LLT<Eigen::MatrixXd> llt(covariance);
  if (llt.info() == Eigen::Success) return llt.matrixL();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(covariance);
  const double largest = eigen.eigenvalues().cwiseAbs().maxCoeff();
  if (eigen.eigenvalues().minCoeff() < -kSymmetryTolerance * largest) {
    throw InvalidInput("the parameter covariance is not positive semi-definite");
  }
  return eigen.eigenvectors() * eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() *
         eigen.eigenvectors().transpose();
}

template <typename Structure>
ModelDraws Draw(const FittedParameters& fitted, int count, analysis::Random& random) {
  constexpr std::size_t kP = Structure::kNames.size();
  // The structure's parameters, in its own order, found by name in `fitted`.
  std::array<std::size_t, kP> at{};
  Eigen::VectorXd mean(static_cast<Eigen::Index>(kP));
  for (std::size_t i = 0; i < kP; ++i) {
    std::optional<std::size_t> found;
    for (std::size_t j = 0; j < fitted.parameters.size(); ++j) {
      if (fitted.parameters[j].name == Structure::kNames[i]) found = j;
    }
    if (!found) {
      throw InvalidInput(fmt::format("parameter {} of order {} is missing ({})",
                                     Structure::kNames[i], Structure::kStructure.order(),
                                     Structure::kStructure.Code()));
    }
    at[i] = *found;
    mean(static_cast<Eigen::Index>(i)) = fitted.parameters[*found].value;
  }
  if (!mean.allFinite()) throw InvalidInput("a parameter value is not finite");
  Eigen::MatrixXd covariance = Eigen::MatrixXd::Zero(kP, kP);
  const std::size_t n = fitted.parameters.size();
  if (fitted.covariance.empty()) {
    for (std::size_t i = 0; i < kP; ++i) {
      const std::optional<double>& sd = fitted.parameters[at[i]].stddev;
      if (sd && !(std::isfinite(*sd) && *sd >= 0.0)) {
        throw InvalidInput(fmt::format("the stddev {} of {} is not finite and >= 0", *sd,
                                       Structure::kNames[i]));
      }
      const auto d = static_cast<Eigen::Index>(i);
      covariance(d, d) = sd ? *sd * *sd : 0.0;
    }
  } else {
    if (fitted.covariance.size() != n) {
      throw InvalidInput(fmt::format("the covariance has {} rows for {} parameters",
                                     fitted.covariance.size(), n));
    }
    for (const auto& row : fitted.covariance) {
      if (row.size() != n) {
        throw InvalidInput(
            fmt::format("a covariance row has {} columns for {} parameters", row.size(), n));
      }
    }
    for (std::size_t i = 0; i < kP; ++i) {
      for (std::size_t j = 0; j < kP; ++j) {
        const double c = fitted.covariance[at[i]][at[j]];
        const double c_t = fitted.covariance[at[j]][at[i]];
        if (!std::isfinite(c)) throw InvalidInput("the covariance is not finite");
        const double scale = std::sqrt(std::abs(fitted.covariance[at[i]][at[i]] *
                                                fitted.covariance[at[j]][at[j]]));
        if (std::abs(c - c_t) > kSymmetryTolerance * scale) {
          throw InvalidInput(fmt::format("the covariance is not symmetric ({} and {})",
                                         Structure::kNames[i], Structure::kNames[j]));
        }
        covariance(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = 0.5 * (c + c_t);
      }
    }
  }
  const Eigen::MatrixXd factor = Factor(covariance);

  ModelDraws draws;
  Eigen::VectorXd z(static_cast<Eigen::Index>(kP));
  std::array<double, kP> values{};
  for (int s = 0; s < count; ++s) {
    bool drawn = false;
    for (int attempt = 0; attempt < kMaxAttemptsPerDraw && !drawn; ++attempt) {
      for (Eigen::Index i = 0; i < z.size(); ++i) z(i) = random.Normal();
      const Eigen::VectorXd x = mean + factor * z;
      for (std::size_t i = 0; i < kP; ++i) values[i] = x(static_cast<Eigen::Index>(i));
      if (const auto model = Structure::FromReported(values)) {
        draws.models.push_back(*model);
        drawn = true;
      } else {
        ++draws.rejected;
      }
    }
    if (!drawn) ++draws.missing;
  }
  return draws;
}

}  // namespace

ModelDraws DrawModels(const FittedParameters& fitted, int count, analysis::Random& random) {
  ThrowIfInvalid(fitted.structure, "FittedParameters::structure");
  if (!structures::IsRegistered(fitted.structure)) {
    throw InvalidInput(
        fmt::format("FittedParameters::structure: {} has no model draws", fitted.structure.Code()));
  }
  if (count < 0) throw InvalidInput(fmt::format("draw count {} is negative", count));
  return structures::WithStructure<ModelDraws>(fitted.structure, [&](auto structure) {
    return Draw<decltype(structure)>(fitted, count, random);
  });
}

}  // namespace identune::ident
