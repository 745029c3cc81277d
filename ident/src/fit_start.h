// What a structure's fit hooks (model_structures.h) see of the fit (private to ident): the
// start of a refinement, the experiment blocks, and the structure-independent start
// builders they call (fit_structure.cpp), so that a structure's definition can hold its own
// starts and deadtime scan without including the fit (fit_structure.h).
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <optional>
#include <vector>

#include "identune/ident/io_data.h"
#include "identune/ident/process_fit.h"

namespace identune::ident::fitting {

// One block per experiment [u_pre, offset].
constexpr int kLevel = 0;   // u_pre, the input level held before the record
constexpr int kOffset = 1;  // the output offset
constexpr int kExperimentSize = 2;

constexpr int kStartsRefined = 3;  // best scan candidates refined by Ceres

/// A point to refine from: a structure's dynamics block, one block per experiment, and its
/// criterion (infinite: not scored).
struct Start {
  std::vector<double> dynamics;
  std::vector<std::array<double, kExperimentSize>> experiments;
  double cost = std::numeric_limits<double>::infinity();
};

/// What a structure's SelectStarts hook may read: the experiments, the prefix of each that
/// the starts are compared on, and the estimation input's range.
struct StartContext {
  const std::vector<IoData>& experiments;
  const std::vector<std::size_t>& counts;
  double u_min = 0.0;
  double u_max = 0.0;
};

// The start at whole-sample delay d: the first-order ARX y[k] = a y[k-1] + b u[k-1-d] + c_e
// (linear least squares, one offset per experiment) gives K, tau and offsets, and the start
// is scored by its simulation error on the first counts[e] samples, the criterion being
// minimised. Empty when the regression is degenerate.
std::optional<Start> DelayStart(const std::vector<IoData>& experiments,
                                const std::vector<std::size_t>& counts, int d,
                                InitialCondition initial);

// The start at whole-sample delay d of the integrator K e^(-theta s)/s behind v = u - u0:
// its exact ZOH form at theta = d Ts is y[k] - y[k-1] = K Ts (u[k-1-d] - u0), a linear
// regression of the differenced output on the delayed input and a constant (shared by the
// experiments, as u0 is). Differencing leaves the regression unbiased (the input is
// exogenous). The start is simulated at rest (the integrating initial condition) and scored
// by its simulation error, with each experiment's offset its mean residual.
std::optional<Start> IntegratorStart(const std::vector<IoData>& experiments,
                                     const std::vector<std::size_t>& counts, int d);

// The whole-sample delays in [0, max_delay_samples] that the full-rate scan tries: all of
// them up to kScanMaxCandidates; beyond, the search goes coarse to fine, so that its cost
// does not grow with the range. The first level scores kScanMaxCandidates (at most) delays,
// multiples of a factor q, on the records' means over blocks of q samples (sampled at q Ts,
// the delay d becomes d / q: a global search at a fraction of the cost), each by the
// simulation error of a first-order ARX with a fractional delay (fit_structure.cpp); each
// further level divides q by kScanLevelRatio and scores the multiples of the finer factor
// within one coarse step of each of the kScanLevelKept best local minima of the level
// above (those within kScanLevelRivalRatio of the best cost), until q is 1: each of the
// last level's minima gives a window of whole delays (a few dozen in all), returned apart.
// A block-mean record is at most kCoarseSamples long, or four times the delay reached if
// longer, like the full-rate scan's prefix. Up to kScanMaxCandidates, one window holds
// every delay. `integrating`: the ARX of the differenced output (IntegratorStart's).
std::vector<std::vector<int>> CandidateDelays(const std::vector<IoData>& experiments,
                                              const std::vector<std::size_t>& counts,
                                              int max_delay_samples, bool integrating);

// A start with its gain K and its gain terms (the structure's kGainTerms: a zero's Tz)
// replaced by the linear least-squares ones for its poles, deadtime, dead zone and
// experiment levels (fit_structure.h).
template <typename Structure>
void FitGains(Start& start, const std::vector<IoData>& experiments,
              const std::vector<std::size_t>& counts);

}  // namespace identune::ident::fitting
