// One-dimensional searches over frequency, in log w (frequency features are spread over
// decades): where a property changes along a bracket, and where a unimodal function peaks.
// The loop analysis refines every grid crossing and peak with these, and so does the
// tuner's fast screen (design/loop_screen.h), so both agree to rounding.
#pragma once

#include <functional>

namespace identune::analysis {

/// The w in [a, b] where `above(w)` changes value (above(a) != above(b) is the caller's
/// promise), by bisection in log w until b - a <= 1e-15 b.
double BisectFrequency(const std::function<bool(double)>& above, double a, double b);

/// The maximiser of g on [a, b], 0 < a < b, g unimodal there: golden-section search in
/// log w, until the bracket is narrower than `log_tolerance` in ln w.
double MaximizeFrequency(const std::function<double(double)>& g, double a, double b,
                         double log_tolerance = 1e-14);

}  // namespace identune::analysis
