#include "atomic_file.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "identune/analysis/error.h"

namespace identune::cli {
namespace {

// The temporary file being written, for the interrupt handler to remove: a fixed buffer,
// because the handler may only call async-signal-safe functions.
char g_temporary[4096];
std::atomic<bool> g_writing{false};

extern "C" void OnInterrupt(int signal) {
  if (g_writing.load()) ::unlink(g_temporary);
  static const char kMessage[] = "identune: interrupted; no partial file is left\n";
  [[maybe_unused]] const ssize_t ignored = ::write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
  ::_exit(128 + signal);
}

// Writes all of `content` to fd; false with errno set on failure.
bool WriteAll(int fd, std::string_view content) {
  const char* data = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t written = ::write(fd, data, left);
    if (written < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += written;
    left -= static_cast<std::size_t>(written);
  }
  return true;
}

[[noreturn]] void Fail(const std::filesystem::path& path, const char* what) {
  throw FileError(fmt::format("{}: cannot {}: {}", path.string(), what, std::strerror(errno)));
}

}  // namespace

void InstallInterruptHandlers() {
  struct sigaction action {};
  action.sa_handler = OnInterrupt;
  sigemptyset(&action.sa_mask);
  ::sigaction(SIGINT, &action, nullptr);
  ::sigaction(SIGTERM, &action, nullptr);
}

void RefuseToReplace(const std::filesystem::path& path, bool replace) {
  if (path.empty() || replace) return;
  std::error_code error;
  if (std::filesystem::is_regular_file(path, error)) {
    throw InvalidInput(fmt::format("{}: exists; give --force to replace it, or --out another file",
                                   path.string()));
  }
}

void WriteFileAtomically(const std::filesystem::path& path, std::string_view content) {
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (std::filesystem::is_directory(status)) {
    throw FileError(fmt::format("{}: is a folder, not a file", path.string()));
  }
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
    // A device or a pipe (/dev/stdout, /dev/full): written in place, never replaced.
    const int fd = ::open(path.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
    if (fd < 0) Fail(path, "open");
    if (!WriteAll(fd, content)) {
      const int saved = errno;
      ::close(fd);
      errno = saved;
      Fail(path, "write");
    }
    if (::close(fd) != 0) Fail(path, "write");
    return;
  }
  const std::filesystem::path folder =
      path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  // Built piecewise: GCC 12 warns falsely (-Wrestrict) on "." + std::string.
  std::string name(".");
  name += path.filename().string();
  name += ".XXXXXX";
  std::string temporary = (folder / name).string();
  if (temporary.size() >= sizeof g_temporary) Fail(path, "use so long a path for");
  // Published before the file exists (mkstemp fills in the name in place), so that an
  // interrupt right after mkstemp removes it.
  std::memcpy(g_temporary, temporary.c_str(), temporary.size() + 1);
  g_writing.store(true);
  const int fd = ::mkstemp(g_temporary);
  if (fd < 0) {
    g_writing.store(false);
    Fail(path, "create a temporary file beside it");
  }
  temporary = g_temporary;
  auto abandon = [&](const char* what) {
    const int saved = errno;
    ::unlink(temporary.c_str());
    g_writing.store(false);
    errno = saved;
    Fail(path, what);
  };
  if (!WriteAll(fd, content)) {
    const int saved = errno;
    ::close(fd);
    errno = saved;
    abandon("write");
  }
  // mkstemp creates 0600; outputs are ordinary files, readable as the umask allows.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  if (::fsync(fd) != 0) {
    const int saved = errno;
    ::close(fd);
    errno = saved;
    abandon("flush");
  }
  if (::close(fd) != 0) abandon("flush");
  if (::rename(temporary.c_str(), path.c_str()) != 0) abandon("rename the temporary file onto");
  g_writing.store(false);
}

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

}  // namespace identune::cli
