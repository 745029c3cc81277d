// Output files are never half-written: the content goes to a temporary file in the same
// folder, is flushed to disk, and is then renamed over the destination, which POSIX makes
// atomic. An interrupted command leaves either the old file or the new one.
#pragma once

#include <filesystem>
#include <string_view>

namespace identune::cli {

/// Writes `content` to `path` atomically. A `path` that exists and is not a regular file (a
/// device such as /dev/stdout or /dev/full, a pipe) is written in place, never replaced.
/// @throws identune::FileError naming the path when the folder is missing or not writable,
/// the path is a folder, or the disk is full.
void WriteFileAtomically(const std::filesystem::path& path, std::string_view content);

/// Called by a command before it starts its work: an existing regular file at `path` is
/// replaced only when the command was told so (`replace`, its --force). Devices and pipes are
/// written in place, not replaced, so they need no --force. An empty path (no --out) passes.
/// @throws identune::InvalidInput "<path>: exists; give --force to replace it, ...".
void RefuseToReplace(const std::filesystem::path& path, bool replace);

/// SIGINT and SIGTERM remove the temporary file being written (if any) and exit with
/// 128 + the signal (130, 143): an interrupted command leaves no partial file.
void InstallInterruptHandlers();

}  // namespace identune::cli
