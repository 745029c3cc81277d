// Second-order forward-mode automatic differentiation in one variable: a value with its
// first and second derivatives, propagated by the chain rule. The mechanism kinematics
// use it for exact velocities and accelerations; S may itself be a ceres::Jet, so that the
// synthesis differentiates the speed with respect to the dimensions as well.
#pragma once

#include <cmath>

namespace identune::design::detail {

template <typename S>
struct Taylor2 {
  S v, d, dd;  // f, f', f''

  static Taylor2 Variable(S x) { return {x, static_cast<S>(1.0), static_cast<S>(0.0)}; }
  static Taylor2 Constant(S x) { return {x, static_cast<S>(0.0), static_cast<S>(0.0)}; }
};

// f(g) from f, f' and f'' at g.v.
template <typename S>
Taylor2<S> Chain(const Taylor2<S>& g, const S& f, const S& f1, const S& f2) {
  return {f, f1 * g.d, f2 * g.d * g.d + f1 * g.dd};
}

template <typename S>
Taylor2<S> operator+(const Taylor2<S>& a, const Taylor2<S>& b) {
  return {a.v + b.v, a.d + b.d, a.dd + b.dd};
}
template <typename S>
Taylor2<S> operator-(const Taylor2<S>& a, const Taylor2<S>& b) {
  return {a.v - b.v, a.d - b.d, a.dd - b.dd};
}
template <typename S>
Taylor2<S> operator-(const Taylor2<S>& a) {
  return {-a.v, -a.d, -a.dd};
}
template <typename S>
Taylor2<S> operator*(const Taylor2<S>& a, const Taylor2<S>& b) {
  return {a.v * b.v, a.d * b.v + a.v * b.d,
          a.dd * b.v + static_cast<S>(2.0) * a.d * b.d + a.v * b.dd};
}
template <typename S>
Taylor2<S> operator*(const S& k, const Taylor2<S>& a) {
  return {k * a.v, k * a.d, k * a.dd};
}
template <typename S>
Taylor2<S> operator+(const Taylor2<S>& a, const S& k) {
  return {a.v + k, a.d, a.dd};
}
template <typename S>
Taylor2<S> Reciprocal(const Taylor2<S>& a) {
  const S inv = static_cast<S>(1.0) / a.v;
  return Chain(a, inv, -inv * inv, static_cast<S>(2.0) * inv * inv * inv);
}
template <typename S>
Taylor2<S> operator/(const Taylor2<S>& a, const Taylor2<S>& b) {
  return a * Reciprocal(b);
}
template <typename S>
Taylor2<S> sin(const Taylor2<S>& a) {
  using std::cos;
  using std::sin;
  const S s = sin(a.v);
  return Chain(a, s, cos(a.v), -s);
}
template <typename S>
Taylor2<S> cos(const Taylor2<S>& a) {
  using std::cos;
  using std::sin;
  const S c = cos(a.v);
  return Chain(a, c, -sin(a.v), -c);
}
template <typename S>
Taylor2<S> sqrt(const Taylor2<S>& a) {
  using std::sqrt;
  const S r = sqrt(a.v);
  return Chain(a, r, static_cast<S>(0.5) / r, static_cast<S>(-0.25) / (r * a.v));
}
template <typename S>
Taylor2<S> acos(const Taylor2<S>& a) {
  using std::acos;
  using std::sqrt;
  const S one_minus = static_cast<S>(1.0) - a.v * a.v;
  const S root = sqrt(one_minus);
  return Chain(a, acos(a.v), static_cast<S>(-1.0) / root, -a.v / (root * one_minus));
}
// atan2(y, x): d = (x y' - y x')/m, dd = ((x y'' - y x'') m - (x y' - y x') m')/m^2 with
// m = x^2 + y^2, m' = 2 (x x' + y y').
template <typename S>
Taylor2<S> atan2(const Taylor2<S>& y, const Taylor2<S>& x) {
  using std::atan2;
  const S m = x.v * x.v + y.v * y.v;
  const S n = x.v * y.d - y.v * x.d;
  const S n1 = x.v * y.dd - y.v * x.dd;
  const S m1 = static_cast<S>(2.0) * (x.v * x.d + y.v * y.d);
  return {atan2(y.v, x.v), n / m, (n1 * m - n * m1) / (m * m)};
}

}  // namespace identune::design::detail
