// The state-space realisation of a transfer function's rational part, the form in which
// simulations and discretisations integrate it. The deadtime is not part of it: callers
// apply it to the input, u(t - theta), exactly.
//
//   const StateSpace ss = Realize(g);   // x' = A x + B u,  y = C x + D u
//
// Controllable canonical form of the monic den(s) = s^n + a1 s^(n-1) + ... + an:
// A has -a1..-an in its first row and ones on the subdiagonal, B = e1, and C, D carry the
// numerator padded to n + 1 coefficients (D its leading one, C_i = b_i - D a_i).
#pragma once

#include <Eigen/Core>

#include "identune/analysis/transfer_function.h"

namespace identune::analysis {

struct StateSpace {
  Eigen::MatrixXd A;     ///< n x n
  Eigen::VectorXd B;     ///< n
  Eigen::RowVectorXd C;  ///< n
  double D = 0.0;

  int state_dimension() const { return static_cast<int>(A.rows()); }
};

/// The controllable canonical realisation of num(s)/den(s); a static gain gives n = 0.
StateSpace Realize(const TransferFunction& g);

}  // namespace identune::analysis
