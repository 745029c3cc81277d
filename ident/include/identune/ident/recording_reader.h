// Reading a recording whatever its format: the one place that picks the reader.
//
// A path ending in ".mat" (in any case: ".MAT" too) is a MATLAB file read by ReadMat
// (mat_reader.h); anything else is CSV, read by ReadCsv (csv_reader.h). The same
// CsvOptions select the signals: column names in a CSV file, variable names (or "NAME:K"
// for column K of a matrix, 1-based) in a .mat file.
//
// Usage:
//   identune::ident::CsvOptions options;
//   options.input_column = "u";
//   options.output_column = "y";
//   identune::ident::IoData a = identune::ident::ReadRecording("run.csv", options);
//   identune::ident::IoData b = identune::ident::ReadRecording("run.mat", options);
#pragma once

#include <filesystem>
#include <string_view>

#include "identune/ident/csv_reader.h"
#include "identune/ident/io_data.h"

namespace identune::ident {

enum class RecordingFormat { kCsv, kMat };

/// kMat for a path whose extension is ".mat" in any case, kCsv otherwise.
RecordingFormat RecordingFormatOf(const std::filesystem::path& path);

/// ReadMat or ReadCsv, by RecordingFormatOf(path).
///
/// @throws identune::FileError    when the file cannot be opened or read.
/// @throws identune::InvalidInput when its content breaks a rule of its format.
IoData ReadRecording(const std::filesystem::path& path, const CsvOptions& options = {});

/// ParseMat or ParseCsv on the file's content already read, by RecordingFormatOf(path);
/// the path names the source in messages. For callers that hash the bytes they parse.
///
/// @throws as ReadRecording.
IoData ParseRecording(std::string_view content, const std::filesystem::path& path,
                      const CsvOptions& options = {});

}  // namespace identune::ident
