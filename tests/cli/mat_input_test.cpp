// MATLAB .mat recordings through the real executable: every command that reads a
// recording takes one, `fit` gives the same models.json from a .mat file as from the same
// samples in CSV, `data info` lists the variables, and bad files exit 2 with one line
// naming the file and variable. The .mat files are written here, with matio.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "identune/ident/csv_reader.h"
#include "support/mat_file.h"
#include "support/shell.h"

namespace {

namespace fs = std::filesystem;
using identune::testing::DoubleArray;
using identune::testing::Shell;
using identune::testing::Slurp;
using identune::testing::WriteMatFile;
using ::testing::HasSubstr;
using ::testing::Not;

struct MatRun {
  int exit_code = -1;
  std::string out;
  std::string err;
};

class MatCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) / (std::string("identune_mat_") + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  MatRun Identune(const std::string& arguments) const {
    MatRun r;
    r.exit_code = Shell(fmt::format("cd '{0}' && '{1}' {2} >'{0}/.out' 2>'{0}/.err'", dir_.string(),
                                    IDENTUNE_EXE, arguments));
    r.out = Slurp(dir_ / ".out");
    r.err = Slurp(dir_ / ".err");
    return r;
  }

  // A short recording of a first-order plant (600 samples at 10 ms), as CSV.
  identune::ident::IoData SimulateRecording() const {
    std::ofstream(dir_ / "model.json") << R"({"num": [2], "den": [0.3, 1], "delay_s": 0.05})";
    const MatRun r = Identune(
        "simulate --model model.json --signal prbs --Ts 0.01 --duration 6 --hold 0.2 "
        "--noise-sd 0.01 --seed 2 --out data.csv");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return identune::ident::ReadCsv(dir_ / "data.csv");
  }

  fs::path dir_;
};

// models.json with every mention of the recording's file name replaced by FILE.
std::string WithoutFileName(std::string text, const std::string& name) {
  for (auto at = text.find(name); at != std::string::npos; at = text.find(name, at)) {
    text.replace(at, name.size(), "FILE");
  }
  return text;
}

TEST_F(MatCli, FitGivesTheSameModelsFromMatAsFromCsv) {
  const identune::ident::IoData d = SimulateRecording();
  const std::size_t n = d.size();
  WriteMatFile(dir_ / "data.mat", MAT_FT_MAT5,
               {DoubleArray("time", {n, 1}, d.time()), DoubleArray("u", {1, n}, d.u()),
                DoubleArray("y", {n, 1}, d.y())},
               /*compress=*/true);
  std::vector<double> log = d.time();
  log.insert(log.end(), d.u().begin(), d.u().end());
  log.insert(log.end(), d.y().begin(), d.y().end());
  WriteMatFile(dir_ / "log.mat", MAT_FT_MAT73, {DoubleArray("log", {n, 3}, log)});

  ASSERT_EQ(Identune("fit data.csv --orders 1 --out csv.json").exit_code, 0);
  const MatRun v5 = Identune("fit data.mat --orders 1 --out v5.json");
  ASSERT_EQ(v5.exit_code, 0) << v5.err;
  const MatRun v73 =
      Identune("fit log.mat --time log:1 --input log:2 --output log:3 --orders 1 --out v73.json");
  ASSERT_EQ(v73.exit_code, 0) << v73.err;
  const std::string csv = WithoutFileName(Slurp(dir_ / "csv.json"), "data.csv");
  EXPECT_EQ(WithoutFileName(Slurp(dir_ / "v5.json"), "data.mat"), csv);
  EXPECT_EQ(WithoutFileName(Slurp(dir_ / "v73.json"), "log.mat"), csv);
  EXPECT_NE(Slurp(dir_ / "v5.json").find("data.mat"), std::string::npos);

  // A validation file may be a .mat file too, and a Ts variable times untimed samples.
  WriteMatFile(dir_ / "untimed.mat", MAT_FT_MAT5,
               {DoubleArray("u", {n, 1}, d.u()), DoubleArray("y", {n, 1}, d.y()),
                DoubleArray("Ts", {1, 1}, {0.01})});
  const MatRun validate = Identune("fit data.csv --validate untimed.mat --orders 1 --json");
  ASSERT_EQ(validate.exit_code, 0) << validate.err;
  EXPECT_NE(validate.out.find(fmt::format("\"validation_samples\": {}", n)), std::string::npos);
}

TEST_F(MatCli, SimulateAndAnalyzeReadMatSignals) {
  const identune::ident::IoData d = SimulateRecording();
  const std::size_t n = d.size();
  WriteMatFile(dir_ / "input.mat", MAT_FT_MAT5,
               {DoubleArray("t", {n, 1}, d.time()), DoubleArray("volts", {n, 1}, d.u())});
  ASSERT_EQ(Identune("simulate --model model.json --signal input.mat --input-column volts "
                     "--time-column t --out replay.csv")
                .exit_code,
            0);
  ASSERT_EQ(Identune("simulate --model model.json --signal data.csv --out again.csv").exit_code, 0);
  EXPECT_EQ(Slurp(dir_ / "replay.csv"), Slurp(dir_ / "again.csv"));

  std::vector<double> r(400);
  for (std::size_t k = 0; k < r.size(); ++k) r[k] = k < 200 ? 0.0 : 1.0;
  WriteMatFile(dir_ / "ref.mat", MAT_FT_MAT5,
               {DoubleArray("r", {r.size(), 1}, r), DoubleArray("Ts", {1, 1}, {0.01})});
  std::ofstream(dir_ / "gains.json") << R"({"Kp": 0.5, "Ti": 0.3, "Td": 0, "b": 1, "N": 10})";
  const MatRun a =
      Identune("analyze --model model.json --pid gains.json --reference ref.mat --Ts 0.01");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_THAT(a.out, HasSubstr("reference profile ref.mat, Ts 0.01 s, 4 s:"));
}

TEST_F(MatCli, DataInfoListsTheVariablesAndSummarisesTheSignals) {
  const std::size_t n = 50;
  std::vector<double> u(n), y(n), log(2 * n);
  for (std::size_t k = 0; k < n; ++k) {
    u[k] = k % 10 < 5 ? 1.0 : 0.0;
    y[k] = std::sin(0.1 * static_cast<double>(k));
    log[k] = u[k];
    log[n + k] = y[k];
  }
  const std::vector<char> note = {'r', 'u', 'n', ' ', '3'};
  std::vector<std::int16_t> counts(n, 7);
  WriteMatFile(dir_ / "run.mat", MAT_FT_MAT5,
               {DoubleArray("u", {n, 1}, u),
                DoubleArray("y", {1, n}, y),
                DoubleArray("log", {n, 2}, log),
                {"note", MAT_C_CHAR, MAT_T_UINT8, {1, 5}, identune::testing::BytesOf(note), 0},
                {"counts", MAT_C_INT16, MAT_T_INT16, {n, 1}, identune::testing::BytesOf(counts), 0},
                DoubleArray("Ts", {1, 1}, {0.02})});
  const MatRun r = Identune("data info run.mat");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("run.mat: MAT file, 6 variables"));
  EXPECT_THAT(r.out, HasSubstr("  u        50x1          double           yes\n"));
  EXPECT_THAT(r.out, HasSubstr("  y        1x50          double           yes\n"));
  EXPECT_THAT(r.out,
              HasSubstr("  log      50x2          double           columns log:1 .. log:2\n"));
  EXPECT_THAT(r.out, HasSubstr("  note     1x5           char             no: char (text)\n"));
  EXPECT_THAT(r.out,
              HasSubstr("  counts   50x1          int16            yes (converted to double)"));
  EXPECT_THAT(r.out, HasSubstr("  Ts       1x1           double           no: scalar"));
  EXPECT_THAT(r.out, HasSubstr("run.mat: 50 samples, Ts 0.02 s"));
  // Signals that the file does not hold: the listing alone, and how to name them.
  const MatRun other = Identune("data info run.mat --input volts --output speed");
  ASSERT_EQ(other.exit_code, 0) << other.err;
  EXPECT_THAT(other.out, HasSubstr("no recording summary: no variable 'volts' or 'speed'"));
  const MatRun columns = Identune("data info run.mat --input log:1 --output log:2");
  EXPECT_THAT(columns.out, HasSubstr("input   log:1"));
}

TEST_F(MatCli, BadMatFilesExitTwoWithOneLineNamingFileAndVariable) {
  const std::size_t n = 20;
  std::vector<double> y(n, 1.0), m(3 * n, 1.0);
  y[3] = y[11] = std::numeric_limits<double>::quiet_NaN();
  WriteMatFile(dir_ / "bad.mat", MAT_FT_MAT5,
               {DoubleArray("u", {n, 1}, std::vector<double>(n, 1.0)), DoubleArray("y", {n, 1}, y),
                DoubleArray("m", {n, 3}, m), DoubleArray("short", {5, 1}, std::vector<double>(5))});
  identune::testing::WriteMatObjectFile(dir_ / "iddata.mat", "data", "iddata");
  std::ofstream(dir_ / "text.mat") << "time,u,y\n" << std::string(300, '0');
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"data info bad.mat --Ts 1",
       "bad.mat: variable 'y': holds 2 NaN values (first at element 4)"},
      {"fit bad.mat --input volts --Ts 1 --out m.json",
       "bad.mat: no variable 'volts' (variables: u, y, m, short)"},
      {"fit bad.mat --input m --Ts 1 --out m.json",
       "bad.mat: variable 'm': is a 20x3 matrix, name a column as m:K (K from 1 to 3)"},
      {"fit bad.mat --input m:4 --output m:1 --Ts 1 --out m.json",
       "bad.mat: variable 'm:4': column 4 asked for, but 'm' is 20x3 with 3 columns"},
      {"fit bad.mat --input short --output u --Ts 1 --out m.json",
       "bad.mat: variables 'short' (5 samples) and 'u' (20 samples) differ in length"},
      {"fit bad.mat --output u --out m.json",
       "bad.mat: no variable 'time' (variables: u, y, m, short), no variable 'Ts' and no sample "
       "time given: --Ts is needed"},
      {"run bad.mat --output u --out run", "no sample time given: --data-Ts is needed"},
      {"fit iddata.mat --out m.json",
       "'data' is a MATLAB object (such as an iddata), which only MATLAB can read: save plain "
       "arrays instead, e.g. u = data.InputData; y = data.OutputData; Ts = data.Ts; "
       "save('iddata.mat','u','y','Ts')"},
      {"data info text.mat", "text.mat: not a MAT file of version 5, 7 or 7.3"},
      {"data info missing.mat", "missing.mat: cannot open for reading"},
      {"simulate --model model.json --signal bad.mat --input-column m --out s.csv",
       "variable 'm': is a 20x3 matrix"},
  };
  std::ofstream(dir_ / "model.json") << R"({"num": [1], "den": [1, 1]})";
  for (const auto& [arguments, message] : cases) {
    const MatRun r = Identune(arguments);
    EXPECT_EQ(r.exit_code, 2) << arguments << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr(message)) << arguments;
    EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 1) << arguments << "\n" << r.err;
    EXPECT_THAT(r.err, Not(HasSubstr("HDF5"))) << arguments;
  }
  EXPECT_FALSE(fs::exists(dir_ / "m.json"));
  EXPECT_FALSE(fs::exists(dir_ / "run"));
}

}  // namespace
