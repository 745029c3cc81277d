// Where the solver's own log goes. Ceres reports through glog (an evaluation that failed, a
// rank-deficient covariance, ...): messages for its developers, not for a user, and, before
// glog is initialised, each one prefixed by a warning of its own. The libraries never set
// up logging (they are libraries); the executable's main and the Python module call this
// once, before any solve.
#pragma once

namespace identune::cli {

/// Initialises glog (once per process; a second call, or a process in which something else
/// initialised it, only sets the level) to write to stderr, never to log files, and only
/// FATAL messages unless `verbose` or the environment variable IDENTUNE_LOG is set to
/// anything but "" or "0" (then everything from INFO up).
void RouteSolverLog(bool verbose);

}  // namespace identune::cli
