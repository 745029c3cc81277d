#include "identune/analysis/state_space.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <complex>

namespace identune::analysis {
namespace {

TEST(Realize, ReproducesTheTransferFunctionAtComplexPoints) {
  // C (sI - A)^-1 B + D must equal num/den; checked at points off the poles.
  const TransferFunction g({2.0, -1.0, 3.0, 4.0}, {1.0, 5.0, 2.0, 7.0});  // biproper
  const StateSpace ss = Realize(g);
  ASSERT_EQ(ss.state_dimension(), 3);
  for (const std::complex<double> s : {std::complex<double>(0.3, 1.0), {-2.0, 0.5}, {0.0, 9.0}}) {
    const Eigen::MatrixXcd resolvent =
        (s * Eigen::MatrixXcd::Identity(3, 3) - ss.A.cast<std::complex<double>>()).inverse();
    const std::complex<double> value =
        (ss.C.cast<std::complex<double>>() * resolvent * ss.B.cast<std::complex<double>>())(0) +
        ss.D;
    EXPECT_NEAR(std::abs(value - g.Evaluate(s)), 0.0, 1e-12 * std::abs(g.Evaluate(s)));
  }
}

TEST(Realize, StaticGainHasNoStates) {
  const StateSpace ss = Realize(TransferFunction({3.0}, {2.0}));
  EXPECT_EQ(ss.state_dimension(), 0);
  EXPECT_DOUBLE_EQ(ss.D, 1.5);
}

}  // namespace
}  // namespace identune::analysis
