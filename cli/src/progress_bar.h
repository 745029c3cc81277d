// A one-line progress bar on stderr for the long steps (tuning, fitting), drawn only when
// stderr is a terminal so that logs and pipes stay clean:
//   tune [##########----------]  100/200  best ISE 0.04578
#pragma once

#include <string>

#include "identune/design/pid_tuner.h"

namespace identune::cli {

class ProgressBar {
 public:
  /// A negative total disables the bar (a caller that draws its own).
  ProgressBar(std::string label, int total);
  ~ProgressBar();  ///< ends the line if anything was drawn
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void Update(int done, const std::string& status);

 private:
  std::string label_;
  int total_;
  bool enabled_;
  bool drawn_ = false;
};

/// The tuner's progress (workflow::Tune's callback) drawn on `bar`: "best ISE 0.04578", or
/// "no feasible candidate yet".
design::TuningProgress TuningStatus(ProgressBar& bar);

}  // namespace identune::cli
