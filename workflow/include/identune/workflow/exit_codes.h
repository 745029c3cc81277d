// The exit codes of the identune executable, as documented in the README.
#pragma once

namespace identune::workflow {

enum ExitCode : int {
  kSuccess = 0,
  kUsageError = 1,        ///< unknown option, missing argument, out-of-range value
  kInvalidInput = 2,      ///< a file that cannot be read or breaks a documented rule
  kNumericalFailure = 3,  ///< did not converge, no feasible controller
  kInternalError = 70,    ///< a bug in identune (EX_SOFTWARE); please report it
};

}  // namespace identune::workflow
