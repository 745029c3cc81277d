// Realistic drive recordings for tests: the one definition that the C++ tests link
// (identune_test_support) and the Python tests run (identune_realistic_recordings, which
// writes each scenario as NAME.csv and NAME.json).
//
//   const RealisticRecording motor = DeadZoneMotor(7);
//   // fit motor.u, motor.y at motor.Ts; compare with motor.truth
//
// Each scenario is a known plant, simulated by exact ZOH with its fractional deadtime
// (first-order lags here, the rest by analysis::SampledPlant, never by ident's fit code),
// with what real recordings have: coloured sensor noise (first-order low-pass filtered
// Gaussian), quantised outputs, a dead zone, torque ripple, closed-loop data. Everything
// is deterministic in the seed (analysis::Random), bit-identical across platforms.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace identune::testing {

struct RealisticRecording {
  std::string name{};       ///< file-name safe: "dead_zone_motor", "fleet_drive_p2d", ...
  std::vector<double> u{};  ///< input [V], u[k] held over [k Ts, (k+1) Ts)
  std::vector<double> y{};  ///< measured output at k Ts, noise and quantisation included
  double Ts = 0.0;          ///< sample time [s]
  std::string family{};     ///< generating structure code: "P1D", "P2D", "P1DI"
  bool dead_zone = false;   ///< v = dz(u - u0) with the zone [c_lo, c_hi] (input_map.h)
  double c_lo = 0.0;        ///< [V], 0 when there is no zone
  double c_hi = 0.0;        ///< [V], 0 when there is no zone
  /// The generating parameters in the order the structure reports them (truth_names):
  /// P1D K, tau, delay_s; P2D b0, a1, a0, delay_s; P1DI K, tau, delay_s, u0.
  std::vector<double> truth{};
  std::vector<std::string> truth_names{};
};

/// Geared DC motor, voltage -> speed [RPM], as an L298N bench recording at Ts = 0.01 s:
/// P1D K 34 RPM/V, tau 0.28 s, theta 0.023 s behind the dead zone [-2.3, 1.9] V; 3 s levels
/// inside and beside the zone. The output is quantised to 0.5 RPM and exactly 0 while the
/// motor stands still (static friction stops it below 0.5 RPM when undriven); moving, it
/// carries ripple of 1.5 % of |speed| at the shaft frequency plus coloured noise.
RealisticRecording DeadZoneMotor(std::uint64_t seed);

/// The paper's plant (Eq. 19) 1778/(s^2 + 81.15 s + 1813) e^(-0.0188 s) at Ts = 1 ms under
/// a random staircase of 40-sample holds, levels in [0, 5] V; output quantised to 0.005.
RealisticRecording ShortHoldStable(std::uint64_t seed, std::size_t samples = 10000);

/// The same plant under holds of 0.3 to 0.5 s (random lengths), 20 s at 1 ms.
RealisticRecording LongHoldStable(std::uint64_t seed);

/// Integrating position axis P1DI (K 2 /(V s), tau 0.05 s, theta 0.012 s, u0 0.3 V) at 1 ms
/// for 20 s, 0.3 s input steps about u0 whose signs keep the position within about +-1.7
/// (an axis with end stops); encoder quantisation 0.001.
RealisticRecording PositionStaircase(std::uint64_t seed);

/// A random drive of a fleet: odd seeds first order (K in [2, 4], tau in [0.05, 0.15] s,
/// theta in [0, 0.03] s, family "P1D"), even seeds second order ("P2D": two real lags or a
/// damped pair, theta in [0, 0.03] s). 10^4 samples at 1 ms of 0.2 s random steps in
/// [-3, 3] V, output quantised to 0.01.
RealisticRecording FleetDrive(std::uint64_t seed);

/// Position drive P1DI (K 0.08 /(V s), tau 0.27 s, theta 0.002 s, u0 -0.09 V) at 1 ms for
/// 25 s, in closed loop under a PD position controller (Kp 40 V/unit, derivative 2 V s/unit
/// filtered by 0.01 s; phase margin 62 deg, closed-loop poles near -2.2 +- 2.7j rad/s, so
/// within 2 % in 2 s) tracking set points in [-0.25, 0.25] held 2 to 4 s. u is the
/// controller's output with a 0.05 V dither, saturated at +-10 V; y the position quantised to
/// 2e-4. WARNING: closed-loop data (the noise feeds back into u).
RealisticRecording ClosedLoopPosition(std::uint64_t seed);

/// One of each scenario, the fleet as two drives (one first, one second order); every
/// scenario draws its own stream from `seed`.
std::vector<RealisticRecording> AllScenarios(std::uint64_t seed);

/// Writes "time,u,y" and one row per sample, numbers as %.17g.
/// @throws identune::FileError when the file cannot be written.
void WriteCsv(const RealisticRecording& recording, const std::string& path);

}  // namespace identune::testing
