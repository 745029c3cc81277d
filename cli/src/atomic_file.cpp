#include "atomic_file.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <string>

#include "identune/analysis/error.h"

namespace identune::cli {
namespace {

// The temporary files being written, for the interrupt handler to remove: fixed buffers,
// because the handler may only call async-signal-safe functions. One slot per concurrent
// writer (`batch` writes from several threads); a writer claims a free slot (kFree ->
// kClaimed), names its file in it and publishes it (kPublished) before the file exists.
constexpr int kSlots = 64;
constexpr std::size_t kPathBytes = 4096;
enum SlotState : int { kFree, kClaimed, kPublished };
struct TemporarySlot {
  char path[kPathBytes] = {};
  std::atomic<int> state{kFree};
  std::atomic<pid_t> writer{0};  ///< the thread writing it
};
TemporarySlot g_temporaries[kSlots];
static_assert(std::atomic<int>::is_always_lock_free, "the interrupt handler reads the slots");
static_assert(std::atomic<pid_t>::is_always_lock_free, "the interrupt handler reads the slots");
// Set by the handler: no new temporary file may be started (a writer that sees it parks).
std::atomic<bool> g_exiting{false};

pid_t ThreadId() { return static_cast<pid_t>(::syscall(SYS_gettid)); }

// On an interrupt the process exits; a thread that would start a file waits for that.
[[noreturn]] void Park() {
  for (;;) ::pause();
}

extern "C" void OnInterrupt(int signal) {
  // No writer starts a file after this (each checks the flag after claiming its slot), and
  // the files being written by other threads are finished (renamed) or abandoned by them
  // within a moment; this thread's own file, if the signal came while it wrote, is removed.
  g_exiting.store(true);
  const pid_t self = ThreadId();
  for (TemporarySlot& slot : g_temporaries) {
    // Other threads' writes take milliseconds: wait up to about 2 s for each.
    timespec pause{0, 1'000'000};
    for (int waited = 0; waited < 2000 && slot.state.load() != kFree && slot.writer.load() != self;
         ++waited) {
      ::nanosleep(&pause, nullptr);
    }
    if (slot.state.load() == kPublished) ::unlink(slot.path);
  }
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

// The process's umask. Reading it means setting it, which races with files and folders
// created on other threads meanwhile: it is read once, on the first call
// (InstallInterruptHandlers makes that call before any thread starts).
mode_t ProcessUmask() {
  static const mode_t mask = [] {
    const mode_t m = ::umask(0);
    ::umask(m);
    return m;
  }();
  return mask;
}

// A free slot, claimed; nullptr when every slot is in use (more concurrent writers than
// kSlots), with errno set.
TemporarySlot* ClaimSlot() {
  for (TemporarySlot& slot : g_temporaries) {
    int expected = kFree;
    if (slot.state.compare_exchange_strong(expected, kClaimed)) {
      slot.writer.store(ThreadId());
      if (g_exiting.load()) {  // an interrupt is removing the temporary files: none more
        slot.state.store(kFree);
        Park();
      }
      return &slot;
    }
  }
  errno = EBUSY;
  return nullptr;
}

}  // namespace

void InstallInterruptHandlers() {
  ProcessUmask();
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
  if (temporary.size() >= kPathBytes) Fail(path, "use so long a path for");
  TemporarySlot* slot = ClaimSlot();
  if (slot == nullptr) Fail(path, "find a free temporary-file slot for");
  // Published before the file exists (mkstemp fills in the name in place), so that an
  // interrupt right after mkstemp removes it.
  std::memcpy(slot->path, temporary.c_str(), temporary.size() + 1);
  slot->state.store(kPublished);
  const int fd = ::mkstemp(slot->path);
  if (fd < 0) {
    slot->state.store(kFree);
    Fail(path, "create a temporary file beside it");
  }
  temporary = slot->path;
  auto abandon = [&](const char* what) {
    const int saved = errno;
    ::unlink(temporary.c_str());
    slot->state.store(kFree);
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
  ::fchmod(fd, 0666 & ~ProcessUmask());
  if (::fsync(fd) != 0) {
    const int saved = errno;
    ::close(fd);
    errno = saved;
    abandon("flush");
  }
  if (::close(fd) != 0) abandon("flush");
  if (::rename(temporary.c_str(), path.c_str()) != 0) abandon("rename the temporary file onto");
  slot->state.store(kFree);
}

}  // namespace identune::cli
