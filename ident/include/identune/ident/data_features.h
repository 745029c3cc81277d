// Features of a recording that choose model structures before any fit: an integrating
// plant (the output ramps while the input is held) and a dead zone (held input levels at
// which the output does not move, while it moves at others).
//
//   const DataFeatures f = DetectFeatures(data);
//   if (f.integrating.shown) ...                         // fit P0DI, P1DI, P2DI
//   if (f.dead_zone.shown) ... *f.dead_zone.upper ...    // fit with an input dead zone
//
// Both look only at holds: maximal runs of exactly constant input of at least
// kMinHoldSamples samples. The last three quarters of a hold are cut into three equal
// segments with output means m1, m2, m3; the noise sigma is the robust (MAD) standard
// deviation of the output's second differences over all holds, divided by sqrt(6), and a
// difference of two segment means is significant beyond kSignificance sigma sqrt(2/n).
//   - A hold ramps when m2 - m1 and m3 - m2 are both significant, of one sign and within a
//     factor kLinearRamp of each other (a ramp, not a settling exponential, whose steps
//     shrink by e^(-T/(4 tau)) for a hold of T), and m3 - m2 is more than kSettledShare of
//     what the hold moved the output by (m3 minus the hold's first sample).
//   - A hold is settled when m3 - m2 is not significant, or within kSettledShare of what
//     the hold moved the output by (the ripple of a moving drive is coloured and grows with
//     speed: against a white-noise bar alone no moving hold would settle); its level is m3.
// Integrating: at least two ramping holds at two input levels, a third or more of the
// classified holds, and the ramp rates r = (m3 - m1) / (segment spacing) follow the input,
// not the output: in the least-squares fit r = alpha u + beta m + c over the holds,
// |beta| (range of m) is below a fifth of the range of r (a self-regulating plant whose
// holds are too short to settle has r = (K u - m) / tau, beta = -1/tau).
// Dead zone (only when not integrating): the settled levels m3, sorted by input and
// averaged per input level, hold a run of at least two input levels whose outputs agree
// within kSignificance standard errors of a difference of level means (sqrt(2) times the
// larger standard error of m3) or one output quantum (quantised data: the smallest step
// between samples when a fifth of them are zero), across at least 5 % of the span of the
// settled input levels, while the gain of the levels beyond the run (the steeper
// side with at least two levels) would have moved the output across the run's input width
// by more than five times that bar. Each edge of the zone is where the line through the
// levels beyond it reaches the zone's output, kept between the last flat and the first
// moving level (halfway between them when only one level lies beyond).
//
// WARNING: a stable plant held for much less than its time constant ramps too: the rate
// test then decides, and needs holds at several levels. A dead zone is only seen where the
// record holds inputs inside it long enough to settle. Holds of a closed-loop record are
// not steps of the plant.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "identune/ident/io_data.h"

namespace identune::ident {

/// Shortest hold (samples) that the detectors look at.
inline constexpr std::size_t kMinHoldSamples = 20;
/// Standard errors beyond which a change of the output's mean is significant.
inline constexpr double kSignificance = 5.0;
/// Share of a hold's own output change (m3 - y at the hold's first sample) within which the
/// change m3 - m2 counts as settled whatever the noise, and beyond which a ramp must go on.
inline constexpr double kSettledShare = 0.03;
/// Largest ratio between the two steps of a ramping hold (and its inverse the smallest).
inline constexpr double kLinearRamp = 1.0 / 0.6;

struct IntegratingEvidence {
  bool shown = false;             ///< the record looks integrating (rules above)
  std::size_t ramping_holds = 0;  ///< holds whose output ramps
  std::size_t settled_holds = 0;  ///< holds whose output settles
  std::size_t ramp_levels = 0;    ///< distinct input levels of the ramping holds
};

struct DeadZoneEvidence {
  bool shown = false;  ///< a run of held levels at which the output does not move
  /// The zone's edges [input unit]: the input below which (lower) or above which (upper)
  /// the output moves; absent when the record holds no level beyond that edge.
  std::optional<double> lower;
  std::optional<double> upper;
  bool reaches_below = false;  ///< held levels below the zone move the output
  bool reaches_above = false;  ///< held levels above the zone move the output
  /// The flat levels' input range and their output [input unit, output unit].
  double flat_input_min = 0.0;
  double flat_input_max = 0.0;
  double flat_output = 0.0;
};

/// A hold whose output settled: its input and the mean of its last quarter (m3).
struct SettledHold {
  double u = 0.0;  ///< [input unit]
  double y = 0.0;  ///< [output unit]
};

struct DataFeatures {
  std::size_t holds = 0;  ///< holds of at least kMinHoldSamples samples
  /// The settled holds in record order: the recording's steady-state points (the static
  /// characteristic a dead zone shows in).
  std::vector<SettledHold> settled;
  /// Output noise sigma estimated from second differences in the holds [output unit].
  double noise_sd = 0.0;
  IntegratingEvidence integrating;
  DeadZoneEvidence dead_zone;
};

/// Detects an integrating plant and a dead zone in one recording (rules above). Never
/// throws for a valid IoData; a record without holds shows neither.
DataFeatures DetectFeatures(const IoData& data);

}  // namespace identune::ident
