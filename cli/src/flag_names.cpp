#include "flag_names.h"

#include <array>
#include <string_view>
#include <utility>

namespace identune::cli {
namespace {

// Field (as the libraries write it) -> flag.
constexpr std::array<std::pair<std::string_view, std::string_view>, 6> kFlags = {{
    {"TuningOptions::ms_limit", "--ms"},
    {"TuningOptions::kp_max", "--kp-max"},
    {"TuningOptions::ti_max", "--ti-max"},
    {"TuningOptions::td_max", "--td-max"},
    {"TuningOptions::b_max", "--b-max"},
    {"TuningOptions::N", "--N"},
}};

}  // namespace

std::string InFlagTerms(std::string message) {
  for (const auto& [field, flag] : kFlags) {
    for (std::size_t at = message.find(field); at != std::string::npos;
         at = message.find(field, at + flag.size())) {
      message.replace(at, field.size(), flag);
    }
  }
  return message;
}

}  // namespace identune::cli
