#include "identune/design/mechanism.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "mechanism_kinematics.h"

namespace identune::design {
namespace {

using detail::Taylor2;

detail::Dimensions<double> Plain(const MechanismDimensions& m) {
  return {m.r1, m.r2, m.r3, m.r4, m.r5, m.r6, m.gamma_rad, m.pitch_mm};
}

}  // namespace

double detail::BranchSign(const MechanismDimensions& m) {
  detail::Pose<Taylor2<double>> pose{};
  const auto q = Taylor2<double>::Constant(0.0);
  double sign = 1.0;
  if (detail::SolvePose(Plain(m), q, 1.0, pose)) {
    const double lead = std::remainder(pose.q4.v, 2.0 * std::numbers::pi);
    sign = lead > 0.0 && lead < std::numbers::pi ? 1.0 : -1.0;
  }
  return m.other_branch ? -sign : sign;
}

bool MechanismDimensions::IsValid(std::string* why) const {
  const std::array<std::pair<const char*, double>, 7> lengths = {{{"r1", r1},
                                                                  {"r2", r2},
                                                                  {"r3", r3},
                                                                  {"r4", r4},
                                                                  {"r5", r5},
                                                                  {"r6", r6},
                                                                  {"pitch_mm", pitch_mm}}};
  for (const auto& [name, value] : lengths) {
    if (!std::isfinite(value) || !(value > 0.0)) {
      if (why) *why = fmt::format("{} {} mm is not positive", name, value);
      return false;
    }
  }
  if (!std::isfinite(gamma_rad)) {
    if (why) *why = "gamma_rad is not finite";
    return false;
  }
  return true;
}

std::optional<MechanismState> EvaluateMechanism(const MechanismDimensions& m, double q, double w) {
  detail::Pose<Taylor2<double>> p{};
  if (!detail::SolvePose(Plain(m), Taylor2<double>::Variable(q), detail::BranchSign(m), p)) {
    return std::nullopt;
  }
  MechanismState s;
  s.q = q;
  auto fill = [w](const Taylor2<double>& x, double& v, double& dv, double& ddv) {
    v = x.v;
    dv = x.d * w;
    ddv = x.dd * w * w;
  };
  fill(p.q3, s.q3, s.q3_dot, s.q3_ddot);
  fill(p.q4, s.q4, s.q4_dot, s.q4_ddot);
  fill(p.q5, s.q5, s.q5_dot, s.q5_ddot);
  fill(p.r7, s.r7, s.r7_dot, s.r7_ddot);
  fill(p.phi, s.phi, s.phi_dot, s.phi_ddot);
  s.dphi_dq = p.phi.d;
  s.d2phi_dq2 = p.phi.dd;
  return s;
}

AssemblyCheck CheckAssembly(const MechanismDimensions& m, int points) {
  AssemblyCheck a;
  const double sign = detail::BranchSign(m);
  for (int i = 0; i < points; ++i) {
    const double q = 2.0 * std::numbers::pi * i / points;
    detail::Pose<Taylor2<double>> p{};
    if (!detail::SolvePose(Plain(m), Taylor2<double>::Constant(q), sign, p)) {
      a.assembles = false;
      a.first_failing_angle = q;
      break;
    }
  }
  std::array<double, 4> l = {m.r1, m.r2, m.r3, m.r4};
  const double shortest = *std::min_element(l.begin(), l.end());
  std::sort(l.begin(), l.end());
  a.grashof = l[0] + l[3] <= l[1] + l[2];
  a.drag_link = a.grashof && m.r1 == shortest;
  a.type = !a.grashof         ? "non-Grashof (no link turns fully)"
           : a.drag_link      ? "drag link (Grashof, ground r1 shortest: both cranks turn fully)"
           : m.r2 == shortest ? "crank-rocker (Grashof, input r2 shortest)"
                              : "Grashof, neither crank turns fully with this ground";
  return a;
}

}  // namespace identune::design
