// Robustness of a feedback loop L(s) = C(s) G(s) e^(-theta s) with the deadtime exact:
// every gain and phase crossover with its margin (as MATLAB's allmargin), the delay margin,
// the peak sensitivities Ms = max |1/(1+L)| (the paper's Eq. 17) and Mt = max |L/(1+L)|,
// with the controller also Mks = max |C/(1+L)| (noise to control), and closed-loop
// stability by the Nyquist criterion on the delayed loop.
//
//   const TransferFunction L = Series(gains.Feedback(), plant);
//   const LoopAnalysis a = AnalyzeLoop(L);
//   if (a.nyquist.stable && a.peaks.Ms <= 1.4) ...
//
// Method. The phase is computed factor by factor, arg L(jw) = arg k + sum arg(jw - z_i) -
// sum arg(jw - p_i) - w theta, so it is continuous from w -> 0+ (-90 degrees per
// integrator) without any grid unwrapping. Features (|poles|, |zeros|, 1/theta) set a
// logarithmic grid, 60 points per decade (loop_limits.h's LoopGrid, the rule the tuner's
// screen shares) and denser around each feature; every sign change
// of |L| - 1 and of the phase through -180 + 360 k, and every local maximum of |S| and
// |T|, is then refined by bisection or golden-section search to machine precision in w.
// A crossing that falls exactly on a grid point is recorded once. Phase crossings are
// listed where their gain margin is at most 1000 (60 dB; kLargestListedGainMargin): the
// grid of a strictly proper loop ends where |L| stays below 1e-3, since a deadtime makes
// crossings beyond endless. A biproper loop's grid ends where its rational part has
// settled at L(inf); with a deadtime its Nyquist curve then circles at |L(inf)| forever,
// so its gain margins tend to 1/|L(inf)| (the headline gain margin may be that limit, at
// an infinite frequency) and Ms, Mt include the limits 1/(1 - |L(inf)|) and
// |L(inf)|/(1 - |L(inf)|). The suprema Ms and Mt always include w -> inf and w -> 0+: Ms
// >= 1 for a strictly proper loop (|S| -> 1); a peak that is only a limit has the
// frequency +inf or 0. A neutral loop (|L(inf)| >= 1 with deadtime) is reported as such.
//
// Nyquist: Z = P + N, with P the open-loop poles in the right half plane and N the
// clockwise encirclements of -1 by L(jw), w from -inf to inf, the contour indented to the
// right of integrators at s = 0 (zeros there need no indentation). The winding of 1 + L is
// tracked on the grid, subdivided wherever its angle moves more than 30 degrees between
// neighbours (nyquist_winding.h, shared with the tuner's LoopScreen).
//
// Conventions. Phase margins are in (-180, 180] degrees; the delay margin of a gain
// crossing is PM [rad]/w_c with PM taken in [0, 360) degrees (the extra delay that brings
// that crossing onto -1). Headline margins: the gain margin closest to 1 (in |log GM|), the
// phase margin smallest in magnitude, the smallest delay margin. Absent quantities are
// std::nullopt (no phase crossover: no gain margin).
#pragma once

#include <optional>
#include <vector>

#include "identune/analysis/discretization.h"
#include "identune/analysis/nyquist_winding.h"
#include "identune/analysis/transfer_function.h"

namespace identune::analysis {

/// Phase crossings with a larger gain margin (|L| < 1e-3) are not listed.
inline constexpr double kLargestListedGainMargin = 1000.0;

struct GainCrossing {
  double frequency_rad_per_s = 0.0;
  double phase_margin_deg = 0.0;
  double delay_margin_s = 0.0;
};

struct PhaseCrossing {
  double frequency_rad_per_s = 0.0;
  double gain_margin = 0.0;  ///< 1/|L| at the crossing (absolute)
};

struct Margins {
  std::vector<GainCrossing> gain_crossings;    ///< increasing frequency
  std::vector<PhaseCrossing> phase_crossings;  ///< increasing frequency
  std::optional<double> gain_margin;
  std::optional<double> gain_margin_db;
  std::optional<double> phase_crossover_rad_per_s;
  std::optional<double> phase_margin_deg;
  std::optional<double> gain_crossover_rad_per_s;
  std::optional<double> delay_margin_s;
};

/// Suprema over all w >= 0 of the continuous loop, limits included: a frequency is 0 or
/// +inf where the supremum is the limit w -> 0+ (|S(0)| = 1/|1 + L(0)| without
/// integrators) or w -> inf.
struct Peaks {
  double Ms = 0.0;
  double Ms_frequency_rad_per_s = 0.0;
  double Mt = 0.0;
  double Mt_frequency_rad_per_s = 0.0;
  /// Mks = sup |C/(1+L)| = sup |C S|, noise to control (u per unit of measured y), when the
  /// controller is given; continuous, the limits are included as for Ms: w -> inf, where it
  /// is |C(inf)| times the limit of |S| (a PID's high-frequency gain Kp (1 + N) for a
  /// strictly proper loop), and w -> 0+, where it is |C(0)/(1 + L(0))| without integrators
  /// and |C/L| -> 1/|G(0)| with the loop's integrators all in C.
  std::optional<double> Mks;
  std::optional<double> Mks_frequency_rad_per_s;
};

struct NyquistVerdict {
  bool stable = false;
  int encirclements = 0;  ///< clockwise encirclements of -1
  int open_loop_rhp_poles = 0;
  int closed_loop_rhp_poles = 0;  ///< Z = P + N; -1 (infinitely many) when neutral
  /// A biproper loop with deadtime and |L(inf)| >= 1 (a PID with an ideal derivative of
  /// enough gain): a neutral delay system, with infinitely many closed-loop poles at or
  /// right of the imaginary axis whatever the margins; stable is false, no margin is
  /// computed and Ms, Mt are infinite.
  bool neutral = false;
};

struct LoopAnalysis {
  Margins margins;
  Peaks peaks;
  NyquistVerdict nyquist;
};

/// @param loop        L(s), proper
/// @param controller  C(s), for Mks (optional)
/// @throws identune::InvalidInput for open-loop poles on the imaginary axis other than
///         s = 0.
LoopAnalysis AnalyzeLoop(const TransferFunction& loop,
                         const std::optional<TransferFunction>& controller = std::nullopt);

/// Curves for plotting: the Nyquist curve of L (with the -1 point and the 1/Ms circle
/// drawn from LoopAnalysis), and Bode curves of L, S = 1/(1+L) and T = L/(1+L), on a
/// logarithmic grid spanning the analysis range.
struct LoopCurves {
  std::vector<double> frequency_rad_per_s;
  std::vector<double> nyquist_real, nyquist_imag;         ///< L(jw)
  std::vector<double> loop_magnitude_db, loop_phase_deg;  ///< phase continuous from w -> 0+
  std::vector<double> sensitivity_db, complementary_sensitivity_db;
};
/// @param points  grid size, >= 2. @throws identune::InvalidInput as AnalyzeLoop. A
///         neutral loop's curves span its features only.
LoopCurves ComputeLoopCurves(const TransferFunction& loop, int points = 300);

/// A discrete-time filter num(z^-1)/den(z^-1), coefficients in increasing powers of z^-1
/// (num[0] + num[1] z^-1 + ...), den[0] != 0: how a sampled controller is written.
struct DiscreteFilter {
  std::vector<double> num;
  std::vector<double> den;
};

/// The sampled loop: the discrete controller C(z) in series with the exact ZOH plant with
/// its fractional delay, evaluated on the unit circle z = e^(j w Ts) for 0 < w <= pi/Ts.
/// Same quantities as AnalyzeLoop; the grid runs from 1e-5 of pi/Ts, or lower to 1e-3 of
/// the loop's slowest root (|ln z|/Ts), up to pi/Ts, and the phase is unwrapped along it,
/// refined until it turns less than 30 degrees between neighbours, starting at -90 degrees per
/// integrator (z = 1); Nyquist counts open-loop poles outside the unit circle and passes z = 1 on
/// the outside, as the s-plane contour passes s = 0 on the right. @throws identune::InvalidInput
/// for an invalid filter or open-loop poles on the unit circle other than z = 1.
LoopAnalysis AnalyzeSampledLoop(const SampledPlant& plant, const DiscreteFilter& controller);

/// The sampled loop's curves, as ComputeLoopCurves, on `points` logarithmically spaced
/// frequencies from 1e-4 of the Nyquist frequency pi/Ts up to it; the phase is unwrapped
/// along the grid from its principal value at the first frequency.
/// @throws identune::InvalidInput for points < 2 or an invalid filter.
LoopCurves ComputeSampledLoopCurves(const SampledPlant& plant, const DiscreteFilter& controller,
                                    int points = 300);

/// The plant alone: the first phase crossover w180, Ku = 1/|G(j w180)| and Tu = 2 pi/w180.
struct UltimateGain {
  std::optional<double> Ku;
  std::optional<double> w180_rad_per_s;
  std::optional<double> Tu_s;
};
UltimateGain ComputeUltimateGain(const TransferFunction& plant);

/// arg L(jw) [rad], continuous from w -> 0+ as described above (exposed for plots/tests).
double ContinuousPhase(const TransferFunction& loop, double frequency_rad_per_s);

}  // namespace identune::analysis
