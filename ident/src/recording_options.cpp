#include "recording_options.h"

#include <fmt/format.h>

#include <cmath>

#include "identune/analysis/error.h"

namespace identune::ident {

void CheckRecordingOptions(const CsvOptions& options, std::string_view format,
                           std::string_view kind) {
  if (options.input_column.empty()) {
    throw InvalidInput(fmt::format("{} options: the input {} is empty", format, kind));
  }
  if (options.output_column.empty()) {
    throw InvalidInput(fmt::format("{} options: the output {} is empty", format, kind));
  }
  if (options.time_column == options.input_column || options.time_column == options.output_column) {
    throw InvalidInput(fmt::format("{} options: {} '{}' is selected both as time and as a signal",
                                   format, kind, options.time_column));
  }
  if (options.Ts && !(std::isfinite(*options.Ts) && *options.Ts > 0.0)) {
    throw InvalidInput(
        fmt::format("CsvOptions::Ts must be positive and finite, got {} s", *options.Ts));
  }
}

}  // namespace identune::ident
