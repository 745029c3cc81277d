#include "identune/workflow/flag_names.h"

#include <algorithm>
#include <array>
#include <string>
#include <string_view>
#include <utility>

namespace identune::workflow {
namespace {

struct FlagName {
  std::string_view field;    ///< as the libraries write it
  std::string_view flag;     ///< the option that sets it
  std::string_view command;  ///< only in this subcommand (empty: in all)
};

// The more specific rows first: `run` and `batch` read the recording's sample time from --data-Ts
// (their --Ts is the controller's).
constexpr std::array<FlagName, 15> kFlags = {{
    {"CsvOptions::Ts", "--data-Ts", "run"},
    {"CsvOptions::Ts", "--data-Ts", "batch"},
    {"CsvOptions::Ts", "--Ts", ""},
    {"TuningOptions::ms_limit", "--ms", ""},
    {"TuningOptions::kp_max", "--kp-max", ""},
    {"TuningOptions::ti_max", "--ti-max", ""},
    {"TuningOptions::td_max", "--td-max", ""},
    {"TuningOptions::b_max", "--b-max", ""},
    {"TuningOptions::N", "--N", ""},
    {"TuningOptions::mt_limit", "--mt", ""},
    {"TuningOptions::mks_limit", "--mks", ""},
    {"TuningOptions::filter_order", "--filter", ""},
    {"TuningOptions::tf_max", "--tf-max", ""},
    {"TuningOptions::Tf", "--tf", ""},
    {"ProcessFitOptions::max_delay_s", "--max-delay-s", ""},
}};

// The settings fields whose flag is not the field's name with dashes.
constexpr std::array<std::pair<std::string_view, std::string_view>, 8> kOtherFlags = {{
    {"ms_limit", "--ms"},
    {"mt_limit", "--mt"},
    {"mks_limit", "--mks"},
    {"filter_order", "--filter"},
    {"Tf", "--tf"},
    {"input_column", "--input"},
    {"output_column", "--output"},
    {"time_column", "--time"},
}};

}  // namespace

std::string FlagOf(std::string_view field) {
  for (const auto& [name, flag] : kOtherFlags) {
    if (name == field) return std::string(flag);
  }
  std::string flag = "--" + std::string(field);
  std::replace(flag.begin() + 2, flag.end(), '_', '-');
  return flag;
}

std::string InFlagTerms(std::string message, std::string_view command) {
  for (const auto& [field, flag, only_in] : kFlags) {
    if (!only_in.empty() && only_in != command) continue;
    for (std::size_t at = message.find(field); at != std::string::npos;
         at = message.find(field, at + flag.size())) {
      message.replace(at, field.size(), flag);
    }
  }
  return message;
}

}  // namespace identune::workflow
