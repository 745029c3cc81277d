// Writes sampled signals as the CSV that ident's reader reads back: a header row of
// column names, then one row per sample, comma-separated, '\n' line ends. Each number is
// fmt's shortest text that reads back to the same double, so a file written and read again
// gives bit-identical samples.
#pragma once

#include <span>
#include <string>
#include <vector>

namespace identune::cli {

struct CsvColumn {
  std::string name;
  std::span<const double> values;
};

/// All columns must have the same length. The text is built in memory and written by the
/// caller (atomically, see atomic_file.h).
std::string FormatCsv(const std::vector<CsvColumn>& columns);

}  // namespace identune::cli
