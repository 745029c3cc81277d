// The CLI's exit codes (workflow/exit_codes.h: batch's summary records them too), by their
// names in the CLI's code.
#pragma once

#include "identune/workflow/exit_codes.h"

namespace identune::cli {

using workflow::ExitCode;
using enum workflow::ExitCode;

}  // namespace identune::cli
