// The static characteristic in front of a process model's linear part (a Hammerstein
// model). The linear part G(s) e^(-theta s) is driven by
//
//     v = dz(u - u0)
//
// where u is the recorded (or commanded) input, u0 the input offset and dz the dead zone
//
//     dz(w) = 0          for lower <= w <= upper
//             w - upper  for w > upper
//             w - lower  for w < lower
//
// and dz(w) = w without a dead zone. The offset is the input at which an integrating plant
// holds still (any bias at the input of an integrator makes its output ramp); the dead
// zone is static friction, a motor that does not move for small drive voltages. A model
// with neither is linear: InputMap{} is the identity.
//
//   const InputMap map{0.0, DeadZone{-2.1, 1.9}};
//   double v = map(3.0);                              // 1.1
//
// The same definition serves the fit (dual numbers: ApplyDeadZone is a template), the
// simulation of every model, the tuner's closed loop and the exported firmware.
#pragma once

#include <optional>
#include <string>

namespace identune::analysis {

struct DeadZone {
  double lower = 0.0;  ///< c_lo [input unit], <= upper
  double upper = 0.0;  ///< c_hi [input unit]
  /// The data reached one side only, and lower = -upper was assumed rather than seen.
  bool assumed_symmetric = false;
};

/// dz(w) as in the header, for any scalar type with comparisons and subtraction (double,
/// ceres::Jet). At the kinks (w == lower or w == upper) the value is 0 and the derivative
/// with respect to w is taken as 0.
template <typename T, typename C>
T ApplyDeadZone(const T& w, const C& lower, const C& upper) {
  if (w > upper) return w - upper;
  if (w < lower) return w - lower;
  return w - w;  // zero of T's type, carrying no derivative
}

struct InputMap {
  double offset = 0.0;              ///< u0 [input unit]
  std::optional<DeadZone> deadzone;  ///< none: dz is the identity

  /// v = dz(u - u0).
  template <typename T>
  T operator()(const T& u) const {
    const T w = u - offset;
    return deadzone ? ApplyDeadZone(w, deadzone->lower, deadzone->upper) : w;
  }
  /// No offset and no dead zone: v = u.
  bool IsIdentity() const { return offset == 0.0 && !deadzone; }
  /// The offset and thresholds finite, lower <= upper.
  bool IsValid(std::string* why) const;
};

}  // namespace identune::analysis
