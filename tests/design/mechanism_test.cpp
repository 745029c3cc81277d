#include "identune/design/mechanism.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "identune/analysis/error.h"
#include "identune/design/mechanism_synthesis.h"

namespace identune::design {
namespace {

constexpr double kPi = std::numbers::pi;
const MechanismDimensions kTable1 = MechanismDimensions::PaperTable1();

// Independent position check: the intersection of the circles about a (radius r3) and b0
// (radius r4), the classic construction, instead of the solver's cosine rule.
std::array<std::array<double, 2>, 2> CouplerPoints(const MechanismDimensions& m, double q) {
  const double ax = m.r2 * std::cos(q), ay = m.r2 * std::sin(q);
  const double ux = ax - m.r1, uy = ay, D = std::hypot(ux, uy);
  const double along = (m.r4 * m.r4 - m.r3 * m.r3 + D * D) / (2 * D);
  const double h = std::sqrt(m.r4 * m.r4 - along * along);
  const double mx = m.r1 + along * ux / D, my = along * uy / D;
  return {{{mx - h * uy / D, my + h * ux / D}, {mx + h * uy / D, my - h * ux / D}}};
}

TEST(EvaluateMechanism, FourBarPositionMatchesTheCircleIntersection) {
  for (const double q : {0.0, kPi / 2, 2.0, 4.0}) {
    const auto s = EvaluateMechanism(kTable1, q, 1.0);
    ASSERT_TRUE(s) << q;
    const double bx = kTable1.r1 + kTable1.r4 * std::cos(s->q4), by = kTable1.r4 * std::sin(s->q4);
    const auto points = CouplerPoints(kTable1, q);
    const double to_first = std::hypot(bx - points[0][0], by - points[0][1]);
    const double to_second = std::hypot(bx - points[1][0], by - points[1][1]);
    EXPECT_LT(std::min(to_first, to_second), 1e-9) << q;
  }
  // At q = 0 by hand: a = (60, 0), d = a - b0 = (46.71, 0), and
  // cos q4 = (r4^2 + d^2 - r3^2)/(2 r4 d) = -0.252925...: q4 = 1.82659 rad, leading q.
  const double d = 60 - 13.29;
  const double q4 = std::acos((60 * 60 + d * d - 84.85 * 84.85) / (2 * 60 * d));
  EXPECT_NEAR(EvaluateMechanism(kTable1, 0.0, 1.0)->q4, q4, 1e-12);
  EXPECT_GT(q4, 0.0);
  EXPECT_LT(q4, kPi);
  MechanismDimensions other = kTable1;
  other.other_branch = true;
  EXPECT_NEAR(EvaluateMechanism(other, 0.0, 1.0)->q4, -q4, 1e-12);
}

TEST(EvaluateMechanism, SliderAndScrewFollowTheirDefinitions) {
  for (const double q : {0.3, 1.7, 5.1}) {
    const auto s = EvaluateMechanism(kTable1, q, 1.0);
    ASSERT_TRUE(s);
    const double px = kTable1.r1 + kTable1.r4 * std::cos(s->q4), py = kTable1.r4 * std::sin(s->q4);
    EXPECT_NEAR(std::hypot(s->r7 - px, kTable1.r6 - py), kTable1.r5, 1e-9);  // rod length
    EXPECT_GT(s->r7, px);                                                    // points in +x
    EXPECT_NEAR(s->phi, 2 * kPi * s->r7 / kTable1.pitch_mm, 1e-12);          // Eq. 3
  }
}

TEST(EvaluateMechanism, DerivativesMatchAHighOrderFiniteDifference) {
  // Six-point central differences (error O(h^6)) made here only; the library's derivatives
  // are exact. w = 2 pi rad/s (60 rpm): x' = x_q w, x'' = x_qq w^2.
  const double w = 2 * kPi, h = 1e-3;
  auto f = [](double q, int which) {
    const auto s = *EvaluateMechanism(kTable1, q, 1.0);
    return which == 0 ? s.r7 : which == 1 ? s.phi : which == 2 ? s.q5 : s.q3;
  };
  for (const double q : {0.4, 2.2, 3.9, 5.8}) {
    const auto s = *EvaluateMechanism(kTable1, q, w);
    const double values[] = {s.r7_dot, s.phi_dot, s.q5_dot, s.q3_dot};
    const double seconds[] = {s.r7_ddot, s.phi_ddot, s.q5_ddot, s.q3_ddot};
    for (int which = 0; which < 4; ++which) {
      auto at = [&](int k) { return f(q + k * h, which); };
      const double d1 =
          (at(3) - 9 * at(2) + 45 * at(1) - 45 * at(-1) + 9 * at(-2) - at(-3)) / (60 * h);
      const double d2 = (2 * at(3) - 27 * at(2) + 270 * at(1) - 490 * at(0) + 270 * at(-1) -
                         27 * at(-2) + 2 * at(-3)) /
                        (180 * h * h);
      EXPECT_NEAR(values[which], d1 * w, 1e-7 * (1 + std::abs(d1 * w))) << q << " " << which;
      EXPECT_NEAR(seconds[which], d2 * w * w, 1e-5 * (1 + std::abs(d2 * w * w)))
          << q << " " << which;
    }
  }
}

TEST(CheckAssembly, Table1IsADragLinkAndALongCouplerIsRefusedWithItsAngle) {
  const AssemblyCheck a = CheckAssembly(kTable1);
  EXPECT_TRUE(a.assembles);
  EXPECT_TRUE(a.grashof);
  EXPECT_TRUE(a.drag_link);
  EXPECT_THAT(a.type, ::testing::HasSubstr("drag link"));
  MechanismDimensions bad = kTable1;
  bad.r3 = 125.0;  // r3 > r2 + r4 - r1 at some angles: the coupler cannot close
  const AssemblyCheck b = CheckAssembly(bad);
  EXPECT_FALSE(b.assembles);
  ASSERT_TRUE(b.first_failing_angle);
  EXPECT_FALSE(EvaluateMechanism(bad, *b.first_failing_angle, 1.0));
}

std::vector<SpeedTarget> Table1Targets(int count) {
  std::vector<SpeedTarget> t;
  for (int i = 0; i < count; ++i) {
    const double q = 2 * kPi * i / count;
    t.push_back({q, EvaluateMechanism(kTable1, q, 1.0)->dphi_dq * 60.0});  // rpm at 60 rpm
  }
  return t;
}

TEST(SynthesizeMechanism, RecoversTheSpeedsOfTable1) {
  SynthesisOptions options;
  options.bounds[2].lower = 80.0;  // Table 1's r3 = 84.85 lies below Eq. 18's 85
  const SynthesisResult r = SynthesizeMechanism(Table1Targets(9), options);
  ASSERT_TRUE(r.found) << r.message;
  EXPECT_LT(r.max_relative_error, 1e-6);
  EXPECT_TRUE(r.assembly.assembles);
  EXPECT_GT(r.feasible_starts, 0);
}

TEST(SynthesizeMechanism, RefusesTooFewTargetsAndBadBounds) {
  EXPECT_THAT([] { SynthesizeMechanism(Table1Targets(5), SynthesisOptions{}); },
              ::testing::ThrowsMessage<InvalidInput>(
                  ::testing::HasSubstr("5 targets are fewer than the 6 unknowns")));
  SynthesisOptions bad;
  bad.bounds[0] = {30, 5};
  EXPECT_THAT([&] { SynthesizeMechanism(Table1Targets(9), bad); },
              ::testing::ThrowsMessage<InvalidInput>(::testing::HasSubstr("bounds of r1")));
}

}  // namespace
}  // namespace identune::design
