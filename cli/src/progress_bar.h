// A one-line progress bar on stderr for the long steps (tuning, fitting), drawn only when
// stderr is a terminal so that logs and pipes stay clean:
//   tune [##########----------]  100/200  best ISE 0.04578
#pragma once

#include <string>

#include "identune/design/pid_tuner.h"
#include "identune/workflow/tune.h"

namespace identune::cli {

class ProgressBar {
 public:
  /// A negative total disables the bar (a caller that draws its own).
  ProgressBar(std::string label, int total);
  ~ProgressBar();  ///< ends the line if anything was drawn
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void Update(int done, const std::string& status);
  /// Another bar now draws on this one's line (which it overwrites): this one neither draws
  /// nor ends the line any more.
  void HandOver() { enabled_ = drawn_ = false; }

 private:
  std::string label_;
  int total_;
  bool enabled_;
  bool drawn_ = false;
};

/// The tuner's progress (workflow::Tune's callback) drawn on `bar`: "best ISE 0.04578" (the
/// objective as workflow::ObjectiveLabel names it), or "no feasible candidate yet".
design::TuningProgress TuningStatus(
    ProgressBar& bar, design::TuningObjective objective = design::TuningObjective::kSetpointIse);

/// The trade-off sweep's progress (workflow::Tune's other callback) drawn on `bar`: "point 3
/// of 10 tuned", on the line of the tuning's bar `tuning`, which it takes over when the sweep
/// starts.
workflow::TradeoffProgress TradeoffStatus(ProgressBar& bar, ProgressBar& tuning);

}  // namespace identune::cli
