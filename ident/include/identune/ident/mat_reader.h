// Reading a recorded experiment from a MATLAB .mat file into an IoData.
//
// A .mat file holds named variables. The same CsvOptions that name a CSV file's columns
// name the variables here: time_column, input_column and output_column each select a
// vector variable, or one column of a matrix variable as "NAME:K". K counts from 1, as
// MATLAB's data(:, K) does: "data:2" is the second column. Every problem is reported in
// one line naming the file and the variable, e.g. "run.mat: variable 'y': holds 3 NaN
// values (first at element 418)", "run.mat: no variable 'u' (variables: volts, speed)".
//
// Usage:
//   identune::ident::CsvOptions options;
//   options.input_column = "volts";
//   options.output_column = "log:3";   // third column of the matrix `log`
//   identune::ident::IoData data = identune::ident::ReadMat("run.mat", options);
//
//   // In MATLAB, from an iddata object (which only MATLAB can read):
//   //   u = data.InputData; y = data.OutputData; Ts = data.Ts; save('run.mat','u','y','Ts')
//
// Format accepted (read with matio, https://github.com/tbeu/matio):
//   - MAT-file versions 5 and 7 (MATLAB's default, compressed or not) and 7.3 (HDF5), as
//     written by MATLAB's save, Octave's save -v7 or -v7.3, scipy.io.savemat or matio. The
//     128-byte MAT header is checked before matio sees the file; version 4 files and other
//     formats are refused (save with -v7 or -v7.3). In a v5/v7 file the structure of every
//     variable (the sizes its parts claim, not its numbers) is checked too, so that a
//     corrupt size cannot make matio allocate gigabytes or read past the end; a compressed
//     variable is inflated once more for that check.
//   - A signal variable is a real, non-sparse numeric or logical array: a row or column
//     vector (NAME), or a 2-D matrix of which one column is taken (NAME:K). Classes double
//     and single are read exactly; the integer classes (int8 .. uint64, common from data
//     loggers) are converted to double, exactly up to 2^53 in magnitude; logical reads as
//     0 and 1. Complex, sparse, char, cell, struct, function-handle and object variables
//     are refused with a message saying what to save instead; so are empty arrays and
//     arrays with more than two dimensions.
//   - NaN and Inf are rejected, as in CSV files. Time [s] must be strictly increasing and
//     uniformly sampled (every step within 1 % of the median step); see IoData.
//
// Timing the samples, in this order:
//   1. A time variable (CsvOptions::time_column, default "time") present in the file times
//      the samples; a given CsvOptions::Ts must agree with it within 1 %, and the time
//      variable's own sample time is used. A variable 'Ts' is then ignored.
//   2. Else a variable named 'Ts' (a real positive scalar [s], as iddata's Ts property is
//      saved) gives time = k * Ts; a given CsvOptions::Ts must agree with it within 1 %, and
//      the file's value is used.
//   3. Else CsvOptions::Ts gives time = k * Ts; without it the file cannot be read.
//   An empty time_column skips step 1.
//
// Thread safety: HDF5, as Debian builds it, is not thread-safe, so every call into matio
// is serialised by one process-wide mutex; readers on several threads are safe but wait
// for each other while matio runs.
//
// WARNING: a v7.3 file is parsed by HDF5, which this reader cannot check first, and
// Debian's HDF5 1.10.8 reads past heap buffers on some corrupt files (found by fuzzing):
// read v7.3 files from trusted sources only. v5/v7 files are checked before matio reads
// them and are fuzzed (fuzz/mat_fuzz.cpp).
//
// WARNING: as with CSV, time is taken to be in seconds whatever the recording meant.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "identune/ident/csv_reader.h"
#include "identune/ident/io_data.h"

namespace identune::ident {

/// One variable of a .mat file, as ListMatVariables describes it.
struct MatVariable {
  std::string name;
  /// MATLAB's class name: "double", "single", "int16", ..., "logical", "char", "cell",
  /// "struct", "object" (an instance of a class such as iddata), "sparse",
  /// "function_handle", or "unknown".
  std::string class_name;
  /// MATLAB's size(): {rows, columns} for a matrix, more for an N-d array.
  std::vector<std::size_t> dims;
  bool complex = false;
  /// Empty when the variable can be read as a signal (a real, non-sparse numeric or
  /// logical vector or 2-D matrix with at least two elements); else why not, e.g.
  /// "char (text)", "complex", "empty", "scalar" (usable as a Ts, not as a signal).
  std::string not_a_signal;
};

/// The variables of a .mat file in the file's order (v7.3 files: alphabetical, as HDF5
/// keeps them), without reading their data.
///
/// @throws identune::FileError    when the file cannot be opened or read.
/// @throws identune::InvalidInput when it is not a MAT file of version 5, 7 or 7.3, or is
///   truncated or corrupt.
std::vector<MatVariable> ListMatVariables(const std::filesystem::path& path);

/// Reads the recording selected by `options` from a .mat file (see the file comment for
/// the selection, the classes read and the timing rules), using the path as the source
/// name in messages. The signals are labelled with the names as selected ("log:3"), no
/// units.
///
/// @throws identune::FileError    when the file cannot be opened or read.
/// @throws identune::InvalidInput with "<file>: [variable '<name>': ]<what is wrong>" when
///   the file is not a MAT file or is corrupt, a selected variable is missing, is not a
///   readable signal (the classes refused above, empty, more than two dimensions), is a
///   matrix named without :K, has no column K, holds NaN or Inf, the signals differ in
///   length or are shorter than IoData::kMinSamples, time breaks IoData's rules, the
///   sample time is missing or two given sample times disagree, or the options are invalid
///   (empty input/output names, time selected as a signal, a non-positive Ts).
IoData ReadMat(const std::filesystem::path& path, const CsvOptions& options = {});

/// ReadMat on a file's content already in memory. For callers that read the bytes anyway,
/// e.g. to hash them, so that what is parsed is what was hashed. matio reads only files,
/// and HDF5 only files with a real path: the bytes are written to a private temporary
/// file (mkstemp in std::filesystem::temp_directory_path()), removed afterwards.
///
/// @param content      the whole file content.
/// @param source_name  what messages call it, usually the file name.
/// @throws identune::InvalidInput as ReadMat; identune::FileError when the temporary file
///   cannot be written.
IoData ParseMat(std::string_view content, std::string_view source_name,
                const CsvOptions& options = {});

/// A size as MATLAB writes it: "1000x3" for {1000, 3}.
std::string FormatMatSize(const std::vector<std::size_t>& dims);

/// The variable that a selection names: "log" for "log:3", the text itself otherwise.
std::string_view MatVariableName(std::string_view selection);

}  // namespace identune::ident
