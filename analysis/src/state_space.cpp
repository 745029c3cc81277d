#include "identune/analysis/state_space.h"

#include <algorithm>
#include <cstddef>
#include <vector>

namespace identune::analysis {

StateSpace Realize(const TransferFunction& g) {
  const int n = g.order();
  const std::vector<double>& den = g.den();
  std::vector<double> num(den.size(), 0.0);  // numerator padded to n + 1 coefficients
  std::copy(g.num().begin(), g.num().end(),
            num.end() - static_cast<std::ptrdiff_t>(g.num().size()));
  StateSpace ss;
  ss.D = num[0];
  ss.A = Eigen::MatrixXd::Zero(n, n);
  ss.B = Eigen::VectorXd::Zero(n);
  ss.C.resize(n);
  for (int i = 0; i < n; ++i) {
    const auto next = static_cast<std::size_t>(i) + 1;
    ss.A(0, i) = -den[next];
    ss.C(i) = num[next] - ss.D * den[next];
    if (i + 1 < n) ss.A(i + 1, i) = 1.0;
  }
  if (n > 0) ss.B(0) = 1.0;
  return ss;
}

}  // namespace identune::analysis
