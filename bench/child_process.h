// Runs a program as a child process and measures it as a user's shell would: the wall time
// of the whole process (start-up, reading the files, the work, writing the outputs) and its
// peak resident memory and its CPU time. For the benchmarks whose targets are stated for a
// whole `identune` command rather than a library call.
//
// The peak is the child's own VmHWM (/proc/PID/status), read every millisecond while it
// runs: wait4's ru_maxrss would not do, as Linux counts in it the memory the process had
// before its exec, which after posix_spawn (vfork) is the parent's, this benchmark's own
// high-water mark.
#pragma once

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace identune::bench {

struct ChildRun {
  int exit_code = -1;               // the child's exit status; -1 when a signal ended it
  double wall_s = 0.0;              // from spawn to exit [s]
  std::int64_t peak_rss_bytes = 0;  // the child's peak resident set size (VmHWM) [bytes]
  double cpu_s = 0.0;               // the child's user + system CPU time [s]
};

/// Runs `argv` (argv[0] a path, no shell), stdout and stderr to /dev/null; throws
/// std::runtime_error when it cannot be started.
inline ChildRun RunChild(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  const auto start = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) throw std::runtime_error("cannot start " + argv.front());
  std::atomic<bool> done{false};
  std::int64_t peak_kib = 0;
  std::thread poll([&] {
    const std::string path = "/proc/" + std::to_string(pid) + "/status";
    while (!done.load()) {
      std::ifstream status_file(path);
      std::string key;
      std::int64_t kib = 0;
      while (status_file >> key) {
        if (key == "VmHWM:" && status_file >> kib) peak_kib = std::max(peak_kib, kib);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  done.store(true);
  poll.join();
  ChildRun run;
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.peak_rss_bytes = peak_kib * 1024;
  const auto seconds = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  run.cpu_s = seconds(usage.ru_utime) + seconds(usage.ru_stime);
  return run;
}

}  // namespace identune::bench
