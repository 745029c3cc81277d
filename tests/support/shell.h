// Helpers of the tests that run programs (the identune executable, compilers, a browser):
// read a whole file, run a shell command for its exit code, or a program in a folder for its
// exit code and output.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace identune::testing {

inline std::string Slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The command's exit code, or -1 when it did not exit normally.
inline int Shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct CommandResult {
  int exit_code = -1;  ///< -1 when it did not exit normally
  std::string out;
  std::string err;
};

/// Runs `executable` with `arguments` (shell words) in `folder`, capturing stdout and stderr
/// (through the files .stdout and .stderr there, removed afterwards).
inline CommandResult RunIn(const std::filesystem::path& folder, const std::string& executable,
                           const std::string& arguments) {
  const std::filesystem::path out = folder / ".stdout", err = folder / ".stderr";
  const std::string command = "cd '" + folder.string() + "' && '" + executable + "' " + arguments +
                              " >'" + out.string() + "' 2>'" + err.string() + "'";
  CommandResult result;
  result.exit_code = Shell(command);
  result.out = Slurp(out);
  result.err = Slurp(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return result;
}

}  // namespace identune::testing
