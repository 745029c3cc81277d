// Output files are never half-written: the content goes to a temporary file in the same
// folder, is flushed to disk, and is then renamed over the destination, which POSIX makes
// atomic. An interrupted command leaves either the old file or the new one.
#pragma once

#include <filesystem>
#include <string_view>

namespace identune::cli {

/// Writes `content` to `path` atomically. @throws identune::FileError naming the path when
/// the folder is missing or not writable, or the disk is full.
void WriteFileAtomically(const std::filesystem::path& path, std::string_view content);

/// Reads a whole file. @throws identune::FileError naming the path if it cannot be read.
std::string ReadFile(const std::filesystem::path& path);

}  // namespace identune::cli
