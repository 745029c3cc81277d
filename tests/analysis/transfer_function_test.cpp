#include "identune/analysis/transfer_function.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "identune/analysis/error.h"

namespace identune::analysis {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(TransferFunction, NormalisesToMonicDenominatorAndStripsNumeratorZeros) {
  const TransferFunction g({0.0, 0.0, 4.0, 2.0}, {2.0, 6.0, 8.0}, 0.5);
  EXPECT_THAT(g.num(), ElementsAre(2.0, 1.0));
  EXPECT_THAT(g.den(), ElementsAre(1.0, 3.0, 4.0));
  EXPECT_EQ(g.order(), 2);
  EXPECT_FALSE(g.is_biproper());
  EXPECT_DOUBLE_EQ(g.delay_s(), 0.5);
}

TEST(TransferFunction, StaticGainOfPaperModelIs1778Over1813) {
  const TransferFunction g({1778}, {1, 81.15, 1813}, 0.0188);
  ASSERT_TRUE(g.StaticGain().has_value());
  EXPECT_DOUBLE_EQ(*g.StaticGain(), 1778.0 / 1813.0);
}

TEST(TransferFunction, StaticGainIsAbsentForAnIntegrator) {
  const TransferFunction g({1}, {1, 2, 0});
  EXPECT_FALSE(g.StaticGain().has_value());
}

TEST(TransferFunction, EvaluatesDelayExactlyOnTheImaginaryAxis) {
  // G(s) = 3/(s + 1) e^(-0.2 s) at s = 2j, by hand: 3/(1 + 2j) = 0.6 - 1.2j, times
  // e^(-0.4j) = cos 0.4 - j sin 0.4.
  const TransferFunction g({3}, {1, 1}, 0.2);
  const std::complex<double> value = g.Evaluate({0.0, 2.0});
  const double c = std::cos(0.4), s = std::sin(0.4);
  EXPECT_NEAR(value.real(), 0.6 * c - 1.2 * s, 1e-14);
  EXPECT_NEAR(value.imag(), -0.6 * s - 1.2 * c, 1e-14);
}

TEST(TransferFunction, PolesOfPaperModelMatchQuadraticFormula) {
  // s^2 + 81.15 s + 1813: discriminant 81.15^2 - 4 * 1813 < 0, so
  // s = -81.15/2 +- j sqrt(4 * 1813 - 81.15^2)/2 (slightly underdamped, zeta = 0.953).
  const TransferFunction g({1778}, {1, 81.15, 1813}, 0.0188);
  const double imaginary = std::sqrt(4 * 1813.0 - 81.15 * 81.15) / 2;
  const auto poles = g.Poles();
  ASSERT_EQ(poles.size(), 2u);
  for (const auto& p : poles) {
    EXPECT_NEAR(p.real(), -81.15 / 2, 1e-10);
    EXPECT_NEAR(std::abs(p.imag()), imaginary, 1e-10);
  }
}

TEST(TransferFunction, ComplexPolesComeInConjugatePairs) {
  const TransferFunction g({100}, {1, 4, 100});  // -2 +- j sqrt(96)
  const auto poles = g.Poles();
  ASSERT_EQ(poles.size(), 2u);
  EXPECT_NEAR(poles[0].real(), -2.0, 1e-12);
  EXPECT_NEAR(std::abs(poles[0].imag()), std::sqrt(96.0), 1e-12);
  EXPECT_NEAR(poles[0].imag(), -poles[1].imag(), 1e-12);
}

TEST(TransferFunction, RejectsZeroLeadingDenominatorCoefficient) {
  EXPECT_THAT(
      [] {
        TransferFunction({1}, {0, 1, 2});
      },
      ThrowsMessage<InvalidInput>(HasSubstr("denominator leading coefficient is 0")));
}

TEST(TransferFunction, RejectsImproperTransferFunction) {
  EXPECT_THAT(
      [] {
        TransferFunction({1, 2, 3}, {1, 2});
      },
      ThrowsMessage<InvalidInput>(
          HasSubstr("improper: numerator degree 2 exceeds denominator degree 1")));
}

TEST(TransferFunction, RejectsNegativeDeadtime) {
  EXPECT_THAT(
      [] {
        TransferFunction({1}, {1, 1}, -0.1);
      },
      ThrowsMessage<InvalidInput>(HasSubstr("deadtime -0.1 s is negative")));
}

TEST(TransferFunction, RejectsNonFiniteCoefficientNamingItsIndex) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(
      [&] {
        TransferFunction({1}, {1, nan});
      },
      ThrowsMessage<InvalidInput>(HasSubstr("denominator coefficient 1 is nan")));
  EXPECT_THAT(
      [&] {
        TransferFunction({1}, {1, 1}, std::numeric_limits<double>::infinity());
      },
      ThrowsMessage<InvalidInput>(HasSubstr("deadtime is not a finite number")));
}

TEST(TransferFunction, RejectsIdenticallyZeroNumerator) {
  EXPECT_THAT(
      [] {
        TransferFunction({0, 0}, {1, 1});
      },
      ThrowsMessage<InvalidInput>(HasSubstr("numerator is identically zero")));
}

}  // namespace
}  // namespace identune::analysis
