#include "identune/workflow/read_file.h"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

#include "identune/analysis/error.h"

namespace identune::workflow {
namespace {

[[noreturn]] void Fail(const std::filesystem::path& path, const char* what) {
  throw FileError(fmt::format("{}: cannot {}: {}", path.string(), what, std::strerror(errno)));
}

}  // namespace

std::string ReadFile(const std::filesystem::path& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    throw FileError(fmt::format("{}: is a folder, not a file", path.string()));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path, "open");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) Fail(path, "read");
  return std::move(buffer).str();
}

}  // namespace identune::workflow
