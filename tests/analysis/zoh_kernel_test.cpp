#include "identune/analysis/zoh_kernel.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "identune/analysis/discretization.h"

namespace identune::analysis {
namespace {

// Closed forms need no matrix exponential: the reference is independent of the kernel.
// Tolerance 1e-14 relative per entry (the kernel is within a few 1e-16; the closed forms
// themselves are evaluated in double with expm1 to avoid cancellation).
constexpr double kZohRel = 1e-14;

void ExpectZohEntry(double actual, double expected, const char* what) {
  EXPECT_NEAR(actual, expected, kZohRel * std::abs(expected)) << what;
}

// A second-order canonical realisation s^2 + a1 s + a2 with poles l1 != l2 (conjugates
// or real). By Sylvester's formula, e^(A t) = f0 I + f1 A with
// f1 = (e^(l1 t) - e^(l2 t))/(l1 - l2), f0 = e^(l1 t) - f1 l1, and
// int_0^t e^(A s) ds = g0 I + g1 A with h(l) = (e^(l t) - 1)/l = t phi(l t) in place of
// e^(l t). With B = e1 the integral's column is (g0 - a1 g1, g1). phi(z) = (e^z - 1)/z is
// summed as its power series sum z^k/(k+1)! for |z| < 1: the quotient would cancel there
// (g1 is of order t^2, the terms of e^z - 1 of order t), by 1e-14 at the paper's 1 ms.
struct SecondOrderHold {
  std::array<double, 4> exp_at;  // row-major
  std::array<double, 2> integral_b;
};

SecondOrderHold SecondOrderClosedForm(std::complex<double> l1, std::complex<double> l2, double t) {
  using C = std::complex<double>;
  // e^z - 1 without cancellation: expm1(x) cos y - 2 sin^2(y/2) + j e^x sin y.
  auto em1 = [](C z) {
    const double x = z.real(), y = z.imag();
    const double s = std::sin(0.5 * y);
    return C(std::expm1(x) * std::cos(y) - 2.0 * s * s, std::exp(x) * std::sin(y));
  };
  const double a1 = -(l1 + l2).real(), a2 = (l1 * l2).real();
  const C e1 = em1(l1 * t) + 1.0, e2 = em1(l2 * t) + 1.0;
  auto h = [&](C l) {
    const C z = l * t;
    if (std::abs(z) >= 1.0) return em1(z) / l;
    C term = 1.0, sum = 1.0;
    for (int k = 1; k < 40; ++k) {
      term *= z / static_cast<double>(k + 1);
      sum += term;
    }
    return t * sum;
  };
  const C h1 = h(l1), h2 = h(l2);
  const double f1 = ((e1 - e2) / (l1 - l2)).real();
  const double f0 = (e1 - f1 * l1).real();
  const double g1 = ((h1 - h2) / (l1 - l2)).real();
  const double g0 = (h1 - g1 * l1).real();
  // A = [[-a1, -a2], [1, 0]].
  return {{f0 - a1 * f1, -a2 * f1, f1, f0}, {g0 - a1 * g1, g1}};
}

// Phi = e^(A Ts), Gamma_b = int_0^(Ts - eps), Gamma_a = e^(A (Ts - eps)) int_0^eps, with
// eps = theta - d Ts as rounded in double (the hold integrals of small t are quadratic in
// t, so the rounding of eps itself would show at 1e-14).
void ExpectSecondOrderZoh(std::complex<double> l1, std::complex<double> l2, double theta, double Ts,
                          int d) {
  const double eps = theta - d * Ts;
  const std::array<double, 2> a = {-(l1 + l2).real(), (l1 * l2).real()};
  const auto zoh = DiscretizeAllPole<double, 2>(a, theta, Ts);
  EXPECT_EQ(zoh.delay_samples, d);
  const SecondOrderHold whole = SecondOrderClosedForm(l1, l2, Ts);
  const SecondOrderHold late = SecondOrderClosedForm(l1, l2, Ts - eps);
  const SecondOrderHold early = SecondOrderClosedForm(l1, l2, eps);
  for (int i = 0; i < 4; ++i) ExpectZohEntry(zoh.phi[i], whole.exp_at[i], "Phi");
  for (int i = 0; i < 2; ++i) {
    ExpectZohEntry(zoh.gamma_b[i], late.integral_b[i], "Gamma_b");
    const double gamma_a =
        late.exp_at[i * 2] * early.integral_b[0] + late.exp_at[i * 2 + 1] * early.integral_b[1];
    ExpectZohEntry(zoh.gamma_a[i], gamma_a, "Gamma_a");
  }
}

TEST(DiscretizeAllPole, FirstOrderMatchesTheClosedFormToRounding) {
  // 1/(s + 1/tau): Phi = e^(-Ts/tau), Gamma_b = tau (1 - e^(-(Ts - eps)/tau)),
  // Gamma_a = e^(-(Ts - eps)/tau) tau (1 - e^(-eps/tau)).
  const double tau = 0.05, Ts = 0.01, eps = 0.004;
  const auto zoh = DiscretizeAllPole<double, 1>({1.0 / tau}, 3 * Ts + eps, Ts);
  EXPECT_EQ(zoh.delay_samples, 3);
  ExpectZohEntry(zoh.phi[0], std::exp(-Ts / tau), "Phi");
  ExpectZohEntry(zoh.gamma_b[0], -tau * std::expm1(-(Ts - eps) / tau), "Gamma_b");
  ExpectZohEntry(zoh.gamma_a[0], std::exp(-(Ts - eps) / tau) * -tau * std::expm1(-eps / tau),
                 "Gamma_a");
}

TEST(DiscretizeAllPole, SecondOrderWithRealPolesMatchesSylvestersFormula) {
  // (s + 10)(s + 40), theta = 2.6 samples of 10 ms.
  ExpectSecondOrderZoh({-10.0, 0.0}, {-40.0, 0.0}, 0.026, 0.01, 2);
}

TEST(DiscretizeAllPole, PaperPlantWithComplexPolesMatchesSylvestersFormula) {
  // s^2 + 81.15 s + 1813 (Eq. 19): poles -40.575 +- 12.910 j; theta 18.5 samples of 1 ms.
  const double sigma = 81.15 / 2, omega = std::sqrt(1813.0 - sigma * sigma);
  ExpectSecondOrderZoh({-sigma, omega}, {-sigma, -omega}, 0.0185, 0.001, 18);
}

TEST(DiscretizeAllPole, StiffPaperPlantAtALongSampleTimeMatchesTheClosedForm) {
  // At Ts = 50 ms, ||A Ts|| ~ 90 (the unbalanced companion form needed seven halvings).
  const double sigma = 81.15 / 2, omega = std::sqrt(1813.0 - sigma * sigma);
  ExpectSecondOrderZoh({-sigma, omega}, {-sigma, -omega}, 0.0188, 0.05, 0);
}

// SampledPlant runs the same kernel: its matrices are DiscretizeAllPole's to the bit, so
// the fit's simulation and Simulate discretise identically by construction. A numerator,
// biproper included, changes only C and D.
TEST(DiscretizeAllPole, IsBitIdenticalToSampledPlant) {
  const std::array<double, 3> a = {60.0, 1100.0, 6000.0};
  for (const double theta : {0.0237, 0.003, 0.0}) {
    const auto zoh = DiscretizeAllPole<double, 3>(a, theta, 0.001);
    for (const TransferFunction& g : {TransferFunction({6000}, {1, 60, 1100, 6000}, theta),
                                      TransferFunction({2, 1, 3, 5}, {1, 60, 1100, 6000}, theta)}) {
      const SampledPlant plant(g, 0.001);
      EXPECT_EQ(zoh.delay_samples, plant.delay_samples());
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) EXPECT_EQ(zoh.phi[i * 3 + j], plant.Phi()(i, j));
        EXPECT_EQ(zoh.gamma_a[i], plant.Gamma_a()(i));
        EXPECT_EQ(zoh.gamma_b[i], plant.Gamma_b()(i));
      }
    }
  }
}

TEST(SplitDelay, SnapsAQuotientJustBelowAWholeNumber) {
  const DelaySplit split = SplitDelay(0.3, 0.1);
  EXPECT_EQ(split.delay_samples, 3);
  EXPECT_EQ(split.fraction_s, 0.0);
  const DelaySplit other = SplitDelay(0.0237, 0.01);
  EXPECT_EQ(other.delay_samples, 2);
  EXPECT_NEAR(other.fraction_s, 0.0037, 1e-15);
}

TEST(DiscretizeAllPole, SnappedDelayHasNoFractionalHold) {
  // theta/Ts = 2.9999999999999996: three whole samples and eps exactly 0, as SampledPlant.
  const auto zoh = DiscretizeAllPole<double, 1>({20.0}, 0.3, 0.1);
  EXPECT_EQ(zoh.delay_samples, 3);
  EXPECT_EQ(zoh.gamma_a[0], 0.0);
  ExpectZohEntry(zoh.gamma_b[0], -std::expm1(-20.0 * 0.1) / 20.0, "Gamma_b");
}

}  // namespace
}  // namespace identune::analysis
