#include "identune/ident/model_draws.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "identune/analysis/error.h"

namespace identune::ident {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr int kDraws = 20000;

// The paper's plant (Eq. 19) with standard deviations of a noisy fit and strongly
// correlated b0 and a0 (the static gain b0/a0 is what the data fix best).
FittedParameters CorrelatedSecondOrder() {
  const std::array<double, 4> sd = {20.0, 1.0, 20.0, 2e-4};
  const std::array<std::array<double, 4>, 4> correlation = {{{1.0, 0.3, 0.95, -0.2},
                                                            {0.3, 1.0, 0.4, 0.1},
                                                            {0.95, 0.4, 1.0, -0.1},
                                                            {-0.2, 0.1, -0.1, 1.0}}};
  FittedParameters fitted;
  fitted.structure = {2, false, false};
  fitted.parameters = {{"b0", 1778.0, sd[0]},
                       {"a1", 81.15, sd[1]},
                       {"a0", 1813.0, sd[2]},
                       {"delay_s", 0.0188, sd[3]}};
  fitted.covariance.assign(4, std::vector<double>(4));
  for (std::size_t i = 0; i < 4; ++i) {
    for (std::size_t j = 0; j < 4; ++j) {
      fitted.covariance[i][j] = correlation[i][j] * sd[i] * sd[j];
    }
  }
  return fitted;
}

// Rows: draws; columns b0, a1, a0, delay_s.
Eigen::MatrixXd SecondOrderSamples(const ModelDraws& draws) {
  Eigen::MatrixXd x(static_cast<Eigen::Index>(draws.models.size()), 4);
  for (std::size_t s = 0; s < draws.models.size(); ++s) {
    const analysis::ProcessModel& m = draws.models[s];
    const auto r = static_cast<Eigen::Index>(s);
    x(r, 0) = m.numerator_gain();
    x(r, 1) = m.den()[1];
    x(r, 2) = m.den()[2];
    x(r, 3) = m.theta();
  }
  return x;
}

Eigen::MatrixXd SampleCovariance(const Eigen::MatrixXd& x) {
  const Eigen::MatrixXd centred = x.rowwise() - x.colwise().mean();
  return centred.transpose() * centred / static_cast<double>(x.rows() - 1);
}

TEST(DrawModels, SampleCovarianceMatchesTheFullCovariance) {
  const FittedParameters fitted = CorrelatedSecondOrder();
  analysis::Random random(42);
  const ModelDraws draws = DrawModels(fitted, kDraws, random);
  ASSERT_EQ(draws.models.size(), static_cast<std::size_t>(kDraws));
  EXPECT_EQ(draws.rejected, 0);  // every parameter lies > 40 sd inside the class
  const Eigen::MatrixXd x = SecondOrderSamples(draws);
  const Eigen::MatrixXd sample = SampleCovariance(x);
  const double n = kDraws;
  for (Eigen::Index i = 0; i < 4; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    // Mean within 5 standard errors sd/sqrt(n).
    EXPECT_NEAR(x.col(i).mean(), fitted.parameters[ui].value,
                5.0 * *fitted.parameters[ui].stddev / std::sqrt(n))
        << i;
    for (Eigen::Index j = 0; j < 4; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      // For normal data the sample covariance s_ij has variance (C_ii C_jj + C_ij^2)/n
      // (Anderson, An Introduction to Multivariate Statistical Analysis, 3rd ed., 3.4):
      // within 5 standard errors.
      const double c = fitted.covariance[ui][uj];
      const double se = std::sqrt((fitted.covariance[ui][ui] * fitted.covariance[uj][uj] + c * c) / n);
      EXPECT_NEAR(sample(i, j), c, 5.0 * se) << i << "," << j;
    }
  }
}

TEST(DrawModels, CorrelatedParametersStayCorrelated) {
  analysis::Random random(7);
  const Eigen::MatrixXd x = SecondOrderSamples(DrawModels(CorrelatedSecondOrder(), kDraws, random));
  const Eigen::MatrixXd s = SampleCovariance(x);
  const double r = s(0, 2) / std::sqrt(s(0, 0) * s(2, 2));
  // The standard error of a sample correlation is about (1 - rho^2)/sqrt(n): 0.0007 here.
  EXPECT_NEAR(r, 0.95, 5.0 * (1.0 - 0.95 * 0.95) / std::sqrt(static_cast<double>(kDraws)));
  // So the static gain b0/a0 scatters far less than independent draws would make it:
  // independent, its relative sd would be about sqrt(2) * 20/1800 = 1.6 %.
  const Eigen::ArrayXd gain = x.col(0).array() / x.col(2).array();
  const double gain_sd = std::sqrt((gain - gain.mean()).square().mean());
  EXPECT_LT(gain_sd / gain.mean(), 0.005);
}

TEST(DrawModels, WithoutCovarianceDrawsEachParameterFromItsStandardDeviation) {
  FittedParameters fitted = CorrelatedSecondOrder();
  fitted.covariance.clear();
  analysis::Random random(3);
  const Eigen::MatrixXd s = SampleCovariance(SecondOrderSamples(DrawModels(fitted, kDraws, random)));
  const double n = kDraws;
  for (Eigen::Index i = 0; i < 4; ++i) {
    const double sd = *fitted.parameters[static_cast<std::size_t>(i)].stddev;
    // s_ii has standard error sqrt(2/n) sd^2; correlations about 1/sqrt(n).
    EXPECT_NEAR(s(i, i), sd * sd, 5.0 * std::sqrt(2.0 / n) * sd * sd) << i;
  }
  EXPECT_NEAR(s(0, 2) / std::sqrt(s(0, 0) * s(2, 2)), 0.0, 5.0 / std::sqrt(n));
}

TEST(DrawModels, RejectsDrawsOutsideTheClassAtTheNormalRate) {
  // tau ~ N(0.05, 0.05^2): P(tau > 0) = Phi(1) = 0.841345; theta ~ N(0.001, 0.002^2):
  // P(theta >= 0) = Phi(0.5) = 0.691462 (standard normal table). Independent, so a draw
  // is kept with p = 0.581758 and each kept draw costs 1/p - 1 = 0.71893 rejections on
  // average (geometric, sd sqrt(1 - p)/p = 1.1125 per draw: 0.0079 over 20000).
  FittedParameters fitted;
  fitted.structure = {1, false, false};
  fitted.parameters = {{"K", 2.0, 0.1}, {"tau", 0.05, 0.05}, {"delay_s", 0.001, 0.002}};
  analysis::Random random(11);
  const ModelDraws draws = DrawModels(fitted, kDraws, random);
  ASSERT_EQ(draws.models.size(), static_cast<std::size_t>(kDraws));
  EXPECT_EQ(draws.missing, 0);
  for (const analysis::ProcessModel& m : draws.models) {
    ASSERT_GT(*m.tau(), 0.0);
    ASSERT_GE(m.theta(), 0.0);
  }
  EXPECT_NEAR(static_cast<double>(draws.rejected) / kDraws, 0.71893, 5.0 * 0.0079);
}

TEST(DrawModels, ThirdOrderDrawsAreStable) {
  // a2 a1 > a0 by 10 % only: many draws break Routh-Hurwitz and are rejected; every kept
  // one has its poles (found by the transfer function's root finder) in the left half plane.
  FittedParameters fitted;
  fitted.structure = {3, false, false};
  fitted.parameters = {
      {"b0", 1.0, 0.01}, {"a2", 1.0, 0.05}, {"a1", 1.0, 0.05}, {"a0", 0.9, 0.05}, {"delay_s", 0.1, 0.0}};
  analysis::Random random(5);
  const ModelDraws draws = DrawModels(fitted, 2000, random);
  EXPECT_GT(draws.rejected, 100);
  ASSERT_EQ(draws.models.size(), 2000u);
  for (const analysis::ProcessModel& m : draws.models) {
    EXPECT_EQ(m.theta(), 0.1);  // a zero stddev keeps the value
    for (const auto& pole : m.ToTransferFunction().Poles()) ASSERT_LT(pole.real(), 0.0);
  }
}

TEST(DrawModels, SameSeedGivesTheSameModels) {
  analysis::Random a(9), b(9), c(10);
  const ModelDraws x = DrawModels(CorrelatedSecondOrder(), 5, a);
  const ModelDraws y = DrawModels(CorrelatedSecondOrder(), 5, b);
  const ModelDraws z = DrawModels(CorrelatedSecondOrder(), 5, c);
  for (std::size_t s = 0; s < 5; ++s) {
    EXPECT_EQ(x.models[s].den(), y.models[s].den());
    EXPECT_EQ(x.models[s].numerator_gain(), y.models[s].numerator_gain());
    EXPECT_NE(x.models[s].den(), z.models[s].den());
  }
}

TEST(DrawModels, RefusesIncompleteOrInvalidParameters) {
  analysis::Random random(1);
  FittedParameters missing = CorrelatedSecondOrder();
  missing.parameters.erase(missing.parameters.begin() + 1);
  missing.covariance.clear();
  EXPECT_THAT([&] { DrawModels(missing, 1, random); },
              ThrowsMessage<InvalidInput>(HasSubstr("parameter a1 of order 2 is missing")));
  FittedParameters ragged = CorrelatedSecondOrder();
  ragged.covariance.pop_back();
  EXPECT_THAT([&] { DrawModels(ragged, 1, random); },
              ThrowsMessage<InvalidInput>(HasSubstr("3 rows for 4 parameters")));
  FittedParameters indefinite = CorrelatedSecondOrder();
  indefinite.covariance[0][2] = indefinite.covariance[2][0] = 2.0 * 20.0 * 20.0;  // |rho| > 1
  EXPECT_THAT([&] { DrawModels(indefinite, 1, random); },
              ThrowsMessage<InvalidInput>(HasSubstr("not positive semi-definite")));
  FittedParameters order = CorrelatedSecondOrder();
  order.structure = {4, false, false};
  EXPECT_THAT([&] { DrawModels(order, 1, random); },
              ThrowsMessage<InvalidInput>(HasSubstr("P4D is not a process-model structure")));
}

TEST(DrawModels, IntegratingDrawsCarryTheirInputOffset) {
  FittedParameters fitted;
  fitted.structure = {1, false, true};  // P1DI
  fitted.parameters = {{"K", 0.8, 0.01}, {"tau", 0.05, 0.002}, {"delay_s", 0.012, 3e-4},
                       {"u0", 2.3, 0.02}};
  analysis::Random random(7);
  const ModelDraws draws = DrawModels(fitted, 2000, random);
  ASSERT_EQ(draws.models.size(), 2000u);
  double sum = 0.0, squares = 0.0;
  for (const analysis::ProcessModel& m : draws.models) {
    ASSERT_EQ(m.structure(), fitted.structure);
    ASSERT_GT(*m.tau(), 0.0);
    ASSERT_EQ(m.den().back(), 0.0);  // the integrator
    sum += m.input().offset;
    squares += m.input().offset * m.input().offset;
  }
  const double mean = sum / 2000.0;
  const double sd = std::sqrt(squares / 2000.0 - mean * mean);
  EXPECT_NEAR(mean, 2.3, 4.0 * 0.02 / std::sqrt(2000.0));
  EXPECT_NEAR(sd, 0.02, 0.002);  // sd of a 2000-sample sd: 0.02/sqrt(4000) = 3e-4
}

TEST(DrawModels, ZeroDrawsKeepTheZeroOnEitherSide) {
  // P2DZ with b1 = 0 +- 10: zeros of both signs, every draw a stable lag.
  FittedParameters fitted;
  fitted.structure = {2, true, false};
  fitted.parameters = {{"b1", 0.0, 10.0},
                       {"b0", 400.0, 5.0},
                       {"a1", 50.0, 1.0},
                       {"a0", 400.0, 5.0},
                       {"delay_s", 0.01, 1e-4}};
  analysis::Random random(8);
  const ModelDraws draws = DrawModels(fitted, 400, random);
  ASSERT_EQ(draws.models.size(), 400u);
  int negative = 0;
  for (const analysis::ProcessModel& m : draws.models) {
    ASSERT_EQ(m.num().size(), 2u);
    if (m.num()[0] < 0.0) ++negative;
  }
  EXPECT_GT(negative, 150);
  EXPECT_LT(negative, 250);
  fitted.parameters.erase(fitted.parameters.begin());
  EXPECT_THAT([&] { DrawModels(fitted, 1, random); },
              ThrowsMessage<InvalidInput>(HasSubstr("parameter b1 of order 2 is missing (P2DZ)")));
}

}  // namespace
}  // namespace identune::ident
