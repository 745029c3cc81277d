#include "identune/workflow/reference_profile.h"

#include <fmt/format.h>

#include <cmath>

#include "identune/analysis/error.h"
#include "identune/ident/recording_reader.h"
#include "identune/workflow/text_format.h"

namespace identune::workflow {

std::vector<double> ReadReferenceProfile(const std::string& path, double Ts) {
  // Only the r column is needed; it is read as both signals.
  ident::CsvOptions columns;
  columns.input_column = "r";
  columns.output_column = "r";
  const ident::IoData profile = ident::ReadRecording(path, columns);
  if (std::abs(profile.Ts() - Ts) > 0.01 * Ts) {
    throw InvalidInput(fmt::format("{}: sample time {} s differs from --Ts {} s", path,
                                   FormatNumber(profile.Ts()), FormatNumber(Ts)));
  }
  return profile.u();
}

}  // namespace identune::workflow
