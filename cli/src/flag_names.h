// Library messages name option fields ("give TuningOptions::kp_max"); the CLI prints them
// in the terms its user typed ("give --kp-max"). One table maps each field the libraries
// name to the flag that sets it.
#pragma once

#include <string>

namespace identune::cli {

/// `message` with every option field of the table replaced by its flag.
std::string InFlagTerms(std::string message);

}  // namespace identune::cli
