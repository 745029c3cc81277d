// The paper's ball-screw drive (its Section II, Figs. 2-6): the motor turns, through a
// reduction gear, the input link of a generalised Oldham coupling, kinematically a
// four-bar linkage, whose output disk drives a slider-crank; the slider moves the nut of a
// ball screw. Lengths in mm, angles in rad.
//
//                       b
//               r3   .-o-.        coupler a-b (r3), output link b0-b (r4) at q4
//            a o----'     \ r4
//          r2 /            \          crank r4 at q4 + gamma about b0,
//            /  q       q4  \         rod r5 to the slider pin c on the line y = r6:
//     a0 o--+--------------o b0           c = (r7, r6)  ------o==== slider ----> x
//           |<---- r1 ---->|
//
//   a0 = (0, 0), b0 = (r1, 0), a = r2 (cos q, sin q), |b - a| = r3, b = b0 + r4 e(q4);
//   crank pin p = b0 + r4 e(q4 + gamma), c = (p_x + sqrt(r5^2 - (r6 - p_y)^2), r6);
//   slider position r7 = c_x (from a0); screw angle phi = 2 pi r7 / pitch (Eq. 3).
//
// Of the two assembly branches of the four-bar, the default is the one whose output link
// leads the input link (q4 - q in (0, pi) at q = 0); `other_branch` selects the other.
// Velocities and accelerations are exact (second-order automatic differentiation through
// the closed-form position solution), at constant input speed w: x' = dx/dq w and
// x'' = d2x/dq2 w^2.
//
//   const MechanismDimensions table1 = MechanismDimensions::PaperTable1();
//   const auto s = EvaluateMechanism(table1, 0.3, 2 * pi);   // q = 0.3 rad at 60 rpm
//   if (s) use(s->phi_dot);                                  // screw speed [rad/s]
#pragma once

#include <optional>
#include <string>

namespace identune::design {

struct MechanismDimensions {
  double r1 = 13.29, r2 = 60.0, r3 = 84.85, r4 = 60.0, r5 = 175.0, r6 = 50.0;  ///< [mm]
  /// Offset of the crank from the output link [rad] and the screw's pitch [mm/rev]: the
  /// paper gives neither; 0 and 10 mm/rev are identune's defaults.
  double gamma_rad = 0.0;
  double pitch_mm = 10.0;
  bool other_branch = false;

  /// The paper's Table 1 (with identune's gamma and pitch).
  static MechanismDimensions PaperTable1() { return {}; }
  /// Names the first rule broken (lengths finite and > 0, gamma finite).
  bool IsValid(std::string* why) const;
};

/// Every link's angle (or the slider's position) with its first and second time
/// derivatives at constant input speed.
struct MechanismState {
  double q = 0.0;                                   ///< input angle [rad]
  double q3 = 0.0, q3_dot = 0.0, q3_ddot = 0.0;     ///< coupler [rad, rad/s, rad/s^2]
  double q4 = 0.0, q4_dot = 0.0, q4_ddot = 0.0;     ///< output link
  double q5 = 0.0, q5_dot = 0.0, q5_ddot = 0.0;     ///< connecting rod
  double r7 = 0.0, r7_dot = 0.0, r7_ddot = 0.0;     ///< slider [mm, mm/s, mm/s^2]
  double phi = 0.0, phi_dot = 0.0, phi_ddot = 0.0;  ///< screw [rad, rad/s, rad/s^2]
  double dphi_dq = 0.0, d2phi_dq2 = 0.0;            ///< the screw's kinematic coefficients
};

/// std::nullopt when the mechanism cannot be assembled at q.
/// @param input_speed  w = dq/dt [rad/s]
std::optional<MechanismState> EvaluateMechanism(const MechanismDimensions& m, double q,
                                                double input_speed);

/// Whether the linkage assembles over a whole input revolution, and its Grashof type.
struct AssemblyCheck {
  bool assembles = true;
  std::optional<double> first_failing_angle;  ///< [rad], when it does not
  bool grashof = false;                       ///< s + l <= p + q for the four-bar's lengths
  bool drag_link = false;  ///< Grashof with the ground shortest: both cranks turn fully
  std::string type;        ///< e.g. "drag link (Grashof, ground r1 shortest)"
};
/// @param points  input angles checked over [0, 2 pi)
AssemblyCheck CheckAssembly(const MechanismDimensions& m, int points = 3600);

}  // namespace identune::design
