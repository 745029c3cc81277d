// The bad-input corpus (tests/data/bad/cases.txt) through the real executable: each case
// gives its exit code and a one-line message naming the file, line or key; nothing is
// written on failure, no output holds NaN or Inf, and the inputs are never modified.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "support/shell.h"

namespace {

namespace fs = std::filesystem;
using identune::testing::Shell;
using identune::testing::Slurp;

std::string Trim(std::string s) {
  const auto a = s.find_first_not_of(' '), b = s.find_last_not_of(' ');
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

// Whether the text holds "nan", "inf" or "infinity" as a word, in any case ("dominant"
// does not count).
bool HasNonFiniteWord(const std::string& text) {
  std::string word;
  for (std::size_t i = 0; i <= text.size(); ++i) {
    const char c = i < text.size() ? text[i] : ' ';
    if (std::isalnum(static_cast<unsigned char>(c))) {
      word += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      continue;
    }
    if (word == "nan" || word == "inf" || word == "infinity") return true;
    word.clear();
  }
  return false;
}

TEST(BadInputCorpus, EveryCaseGivesItsExitCodeAndMessage) {
  const fs::path corpus = IDENTUNE_SOURCE_DIR "/tests/data/bad";
  std::map<std::string, std::string> before;
  for (const auto& e : fs::directory_iterator(corpus)) before[e.path().string()] = Slurp(e.path());
  std::istringstream lines(Slurp(corpus / "cases.txt"));
  std::string line;
  int cases = 0;
  while (std::getline(lines, line)) {
    if (line.empty() || line.front() == '#') continue;
    const auto first = line.find('|'), second = line.find('|', first + 1);
    ASSERT_NE(second, std::string::npos) << line;
    const int exit_code = std::stoi(line.substr(0, first));
    const std::string message = Trim(line.substr(first + 1, second - first - 1));
    std::string arguments = Trim(line.substr(second + 1));
    const fs::path out = fs::path(::testing::TempDir()) / fmt::format("identune_bad_{}", cases);
    fs::remove_all(out);
    fs::create_directories(out);
    std::ofstream(out / "long_line.csv") << std::string(2 << 20, 'x');
    for (auto at = arguments.find("{out}"); at != std::string::npos; at = arguments.find("{out}"))
      arguments.replace(at, 5, out.string());
    const int code =
        Shell(fmt::format("cd '{}' && '{}' {} >'{}/stdout' 2>'{}/stderr'", corpus.string(),
                          IDENTUNE_EXE, arguments, out.string(), out.string()));
    const std::string err = Slurp(out / "stderr"), text = Slurp(out / "stdout");
    EXPECT_EQ(code, exit_code) << arguments << "\n" << err;
    EXPECT_THAT(exit_code == 0 ? text : err, ::testing::HasSubstr(message)) << arguments;
    if (exit_code != 0) {
      // One line, short enough to read.
      EXPECT_LE(std::count(err.begin(), err.end(), '\n'), 2) << arguments;
      EXPECT_LT(err.size(), 400u) << arguments;
      for (const auto& e : fs::directory_iterator(out)) {
        const std::string name = e.path().filename().string();
        EXPECT_TRUE(name == "stdout" || name == "stderr" || name == "long_line.csv")
            << arguments << " wrote " << name;
      }
    }
    EXPECT_FALSE(HasNonFiniteWord(text)) << arguments << " printed a non-finite number";
    fs::remove_all(out);
    ++cases;
  }
  EXPECT_GE(cases, 30);
  for (const auto& [path, content] : before) EXPECT_EQ(Slurp(path), content) << path << " changed";
}

}  // namespace
