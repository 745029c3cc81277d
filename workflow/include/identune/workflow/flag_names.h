// Library messages name option fields ("give TuningOptions::kp_max"); the CLI prints them
// in the terms its user typed ("give --kp-max"). One table maps each field the libraries
// name to the flag that sets it.
#pragma once

#include <string>
#include <string_view>

namespace identune::workflow {

/// `message` with every option field of the table replaced by the flag that sets it in
/// subcommand `command` (e.g. "run"; empty: the flag most commands use).
std::string InFlagTerms(std::string message, std::string_view command = {});

/// The flag that sets the settings field `field` (workflow::SettingError's):
/// "--" and the field with its underscores as dashes ("max_delay_s": "--max-delay-s"), but
/// where a flag is named otherwise ("ms_limit": "--ms", "input_column": "--input").
std::string FlagOf(std::string_view field);

}  // namespace identune::workflow
