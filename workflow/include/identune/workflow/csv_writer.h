// Writes sampled signals as the CSV that ident's reader reads back: a header row of
// column names, then one row per sample, comma-separated, '\n' line ends. Each number is
// fmt's shortest text that reads back to the same double, so a file written and read again
// gives bit-identical samples.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace identune::workflow {

struct CsvColumn {
  std::string name;
  std::span<const double> values;
};

/// All columns must have the same length. The text is built in memory and written by the
/// caller (atomically, see atomic_file.h).
std::string FormatCsv(const std::vector<CsvColumn>& columns);

/// `field` as one field of a CSV row (RFC 4180): in double quotes, with its quotes doubled,
/// when it holds a comma, a quote or a line break, or starts or ends with a space or tab
/// (which a reader may trim); else as it is.
std::string CsvField(std::string_view field);

}  // namespace identune::workflow
