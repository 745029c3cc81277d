// Reading a recorded experiment from a CSV file into an IoData.
//
// The file is a table with one header row naming the columns and one row per sample.
// Three columns are selected by name: the time stamps, the input u and the output y;
// other columns are carried along unread. Every problem is reported with the file name
// and the 1-based line number, e.g. "run3.csv:418: column 'y': 'nan' is not a finite
// number", so a user can open the file at that line.
//
// Usage:
//   identune::ident::CsvOptions options;
//   options.input_column = "volts";
//   options.output_column = "speed";
//   identune::ident::IoData data = identune::ident::ReadCsv("run3.csv", options);
//
//   // A file without a time column, sampled at 1 kHz:
//   identune::ident::IoData data2 = identune::ident::ReadCsv("log.csv", {.Ts = 0.001});
//
// Format accepted:
//   - Separator, detected from the header line: ';' if the header holds one (outside
//     double quotes), else a tab if it holds one, else ','. With ';' or tab separators a
//     decimal comma ("1,5") is accepted as well as a decimal point.
//   - Header cells may be double-quoted ("" inside quotes is one quote) and may carry a
//     unit: "y [rad/s]" or "y (rad/s)" is column y with unit rad/s. Column names are
//     trimmed and then matched case-sensitively. A quoted cell cannot span lines.
//   - A UTF-8 byte-order mark, LF or CRLF line ends, blank lines and comment lines (first
//     non-blank character '#', anywhere in the file, also before the header) are accepted.
//   - The selected columns must hold numbers as std::from_chars reads them (decimal or
//     scientific notation; surrounding spaces and a leading '+' are accepted; a cell may
//     be double-quoted). NaN and Inf are rejected. Other columns may hold anything, but
//     every row must have exactly as many cells as the header.
//   - Time [s] must be strictly increasing and uniformly sampled (every step within 1 %
//     of the median step); see IoData for the remaining rules.
//
// WARNING: the time column is taken to be in seconds whatever unit its header names; a
// time column in milliseconds gives a Ts 1000 times too large (Summarize warns about
// integer time stamps with Ts >= 1).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "identune/ident/io_data.h"

namespace identune::ident {

/// Which columns to read and how to time the samples.
struct CsvOptions {
  /// Header name of the time column [s]. Empty: ignore any time column and use Ts.
  std::string time_column = "time";
  /// Header name of the input column.
  std::string input_column = "u";
  /// Header name of the output column.
  std::string output_column = "y";
  /// Sample time [s]. Required when the file has no time column (time is then k * Ts).
  /// When the file has a time column too, the two must agree within 1 % and the time
  /// column's own sample time is used.
  // The {} lets a designated initializer omit Ts without a GCC 12 -Wextra warning.
  std::optional<double> Ts{};
};

/// Reads the whole file (opened read-only, in binary mode) and parses it with ParseCsv,
/// using the path as the source name in messages.
///
/// @throws identune::FileError    when the file cannot be opened or read.
/// @throws identune::InvalidInput when its content breaks a rule (see ParseCsv).
IoData ReadCsv(const std::filesystem::path& path, const CsvOptions& options = {});

/// Parses CSV text already in memory. Exposed for tests, benchmarks and callers that
/// read from somewhere other than a file.
///
/// @param text         the whole file content.
/// @param source_name  what messages call the text, usually the file name.
/// @param options      the columns to select and the optional sample time.
/// @returns an IoData labelled with the header's column names and units.
/// @throws identune::InvalidInput with "<source>[:<line>]: <what is wrong>" when the text
///   is empty or not text (holds NUL bytes), has no header or no data rows, a selected
///   column is missing or duplicated, a row has a different number of cells than the
///   header, a selected cell is not a finite number, time is not strictly increasing or
///   not uniformly sampled, there are fewer than IoData::kMinSamples rows, there is no
///   time column and no Ts, the given Ts disagrees with the time column, or the options
///   are invalid (empty input/output column names, the time column selected as a signal,
///   a Ts that is not positive and finite). Input and output may name the same column: a
///   caller that needs one signal only reads it as both.
IoData ParseCsv(std::string_view text, std::string_view source_name,
                const CsvOptions& options = {});

}  // namespace identune::ident
