#include "identune/workflow/csv_writer.h"

#include <fmt/format.h>

#include <iterator>

#include "identune/analysis/error.h"

namespace identune::workflow {

std::string FormatCsv(const std::vector<CsvColumn>& columns) {
  if (columns.empty()) throw InvalidInput("CSV needs at least one column");
  const std::size_t rows = columns.front().values.size();
  for (const CsvColumn& column : columns) {
    if (column.values.size() != rows) {
      throw InvalidInput(fmt::format("CSV column '{}' has {} rows, '{}' {}", column.name,
                                     column.values.size(), columns.front().name, rows));
    }
  }
  fmt::memory_buffer out;
  for (std::size_t c = 0; c < columns.size(); ++c) {
    fmt::format_to(std::back_inserter(out), "{}{}", c == 0 ? "" : ",", columns[c].name);
  }
  out.push_back('\n');
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (c > 0) out.push_back(',');
      fmt::format_to(std::back_inserter(out), "{}", columns[c].values[r]);
    }
    out.push_back('\n');
  }
  return fmt::to_string(out);
}

std::string CsvField(std::string_view field) {
  const auto blank = [](char c) { return c == ' ' || c == '\t'; };
  const bool quote = field.find_first_of(",\"\r\n") != std::string_view::npos ||
                     (!field.empty() && (blank(field.front()) || blank(field.back())));
  if (!quote) return std::string(field);
  std::string out = "\"";
  for (const char c : field) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

}  // namespace identune::workflow
