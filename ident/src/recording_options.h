// The rules on a CsvOptions that both readers apply (csv_reader.cpp, mat_reader.cpp), in
// one place.
#pragma once

#include <string_view>

#include "identune/ident/csv_reader.h"

namespace identune::ident {

/// Throws identune::InvalidInput when the input or output name is empty, the time name is
/// also selected as a signal, or Ts is given but not positive and finite. `format` and
/// `kind` word the messages: ("CSV", "column") or ("MAT", "variable").
void CheckRecordingOptions(const CsvOptions& options, std::string_view format,
                           std::string_view kind);

}  // namespace identune::ident
