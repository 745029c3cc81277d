// The mechanism's position analysis as a template (mechanism.h explains the geometry), so
// that one definition serves the double API (with Taylor2 for exact derivatives in q)
// and the synthesis (with Taylor2 of ceres::Jet, for derivatives in the dimensions too).
#pragma once

#include <cmath>
#include <numbers>

#include "identune/design/mechanism.h"
#include "taylor2.h"

namespace identune::design::detail {

template <typename S>
struct Dimensions {
  S r1, r2, r3, r4, r5, r6, gamma;
  double pitch_mm;
};

template <typename T>
struct Pose {
  T q4;   // output link angle [rad]
  T q3;   // coupler angle [rad]
  T q5;   // connecting-rod angle [rad]
  T r7;   // slider position [mm]
  T phi;  // screw angle [rad]
};

template <typename S>
S ValueOf(const S& x) {
  return x;
}

// Solves the loop at input angle q on branch `sign` (+1 or -1). False when the linkage
// cannot be assembled there (the coupler cannot close, or the rod cannot reach the line).
template <typename S, typename T>
bool SolvePose(const Dimensions<S>& m, const T& q, double sign, Pose<T>& out) {
  using std::acos;
  using std::atan2;
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T ax = m.r2 * cos(q), ay = m.r2 * sin(q);
  const T dx = ax + T::Constant(-m.r1);
  const T& dy = ay;  // the ground link lies along x
  const T d2 = dx * dx + dy * dy;
  if (!(d2.v > static_cast<S>(0.0))) return false;
  const T dn = sqrt(d2);
  // d . e(q4) = (r4^2 + |d|^2 - r3^2)/(2 r4): cos(q4 - delta) = that / |d|.
  const T k = (d2 + (m.r4 * m.r4 - m.r3 * m.r3)) / T::Constant(static_cast<S>(2.0) * m.r4);
  const T c = k / dn;
  if (!(c.v < static_cast<S>(1.0) && c.v > static_cast<S>(-1.0))) return false;
  const T delta = atan2(dy, dx);
  out.q4 = delta + (sign > 0 ? acos(c) : -acos(c));
  const T bx = T::Constant(m.r1) + m.r4 * cos(out.q4), by = m.r4 * sin(out.q4);
  out.q3 = atan2(by - ay, bx - ax);
  const T crank = out.q4 + m.gamma;
  const T px = T::Constant(m.r1) + m.r4 * cos(crank), py = m.r4 * sin(crank);
  const T h = T::Constant(m.r6) - py;
  const T reach = T::Constant(m.r5 * m.r5) - h * h;
  if (!(reach.v > static_cast<S>(0.0))) return false;
  const T along = sqrt(reach);
  out.q5 = atan2(h, along);
  out.r7 = px + along;
  out.phi = static_cast<S>(2.0 * std::numbers::pi / m.pitch_mm) * out.r7;
  return true;
}

/// +1 or -1: the branch `m` selects (the default leads the input link at q = 0).
double BranchSign(const MechanismDimensions& m);

}  // namespace identune::design::detail
