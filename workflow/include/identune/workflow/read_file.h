// The one way the workflow reads a file the user named (a model, gains or reference file):
// whole, with the path in the message when it cannot be read.
#pragma once

#include <filesystem>
#include <string>

namespace identune::workflow {

/// Reads a whole file. @throws identune::FileError naming the path if it cannot be read.
std::string ReadFile(const std::filesystem::path& path);

}  // namespace identune::workflow
