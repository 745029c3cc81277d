// The identune executable end to end: exit codes, messages and files, run as a user would.
#include <fcntl.h>
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/inotify.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <complex>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "identune/analysis/discretization.h"
#include "identune/analysis/loop_analysis.h"
#include "identune/analysis/simulation.h"
#include "identune/design/refined_pid.h"
#include "identune/ident/csv_reader.h"
#include "identune/ident/model_comparison.h"
#include "realistic_recording.h"
#include "support/interrupt.h"
#include "support/shell.h"

namespace {

namespace fs = std::filesystem;
using identune::testing::Slurp;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

using Result = identune::testing::CommandResult;

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    folder_ = fs::path(::testing::TempDir()) / (std::string("identune_cli_") + info->name());
    fs::remove_all(folder_);
    fs::create_directories(folder_);
  }
  void TearDown() override { fs::remove_all(folder_); }

  // Runs identune with `arguments` (shell words) in the test's folder.
  Result Run(const std::string& arguments) const {
    return identune::testing::RunIn(folder_, IDENTUNE_EXE, arguments);
  }

  void Write(const std::string& name, const std::string& content) const {
    std::ofstream(folder_ / name, std::ios::binary) << content;
  }

  // Files in the folder other than the ones the test wrote itself.
  std::vector<std::string> Listing() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(folder_)) {
      names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }

  fs::path folder_;
};

constexpr const char* kPaperModel =
    R"({"num": [1778], "den": [1, 81.15, 1813], "delay_s": 0.0188})";

TEST_F(Cli, VersionPrintsTheProjectVersion) {
  const Result r = Run("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, StartsWith("identune 0."));
}

// The top level reads at a glance: each command on one line of at most 110 characters
// (name and a one-line description), and nothing else between the list and the footer.
TEST_F(Cli, HelpListsEachSubcommandOnOneLine) {
  const Result r = Run("--help");
  EXPECT_EQ(r.exit_code, 0);
  const std::string commands[] = {"run",    "fit",   "tune", "analyze",  "export",
                                  "report", "batch", "data", "simulate", "mechanism"};
  const auto begin = r.out.find("Subcommands:\n");
  ASSERT_NE(begin, std::string::npos) << r.out;
  std::istringstream lines(r.out.substr(begin + 13));
  std::string line;
  std::vector<std::string> listed;
  while (std::getline(lines, line) && !line.empty()) {
    EXPECT_LE(line.size(), 110U) << line;
    std::istringstream words(line);
    std::string name;
    words >> name;
    listed.push_back(name);
  }
  EXPECT_THAT(listed, ::testing::ElementsAreArray(commands));
  EXPECT_THAT(r.out, HasSubstr("identune COMMAND --help"));
}

// Each command's help groups its options (what is read, what is written) and ends with an
// example that names the command.
TEST_F(Cli, EachCommandsHelpGroupsItsOptionsAndGivesAnExample) {
  for (const std::string command : {"run", "fit", "tune", "analyze", "export", "report", "batch",
                                    "data info", "simulate", "mechanism", "mechanism analyze",
                                    "mechanism synthesize", "mechanism track"}) {
    const Result r = Run(command + " --help");
    EXPECT_EQ(r.exit_code, 0) << command;
    EXPECT_THAT(r.out, HasSubstr("\nExample")) << command;
    EXPECT_THAT(r.out, HasSubstr("\n  identune " + command)) << command;
    if (command != "mechanism" && command != "data info") {
      EXPECT_THAT(r.out, HasSubstr("\nOutput:\n")) << command;
    }
  }
  const Result fit = Run("fit --help");
  for (const char* group : {"\nInput:\n", "\nModel:\n", "\nOutput:\n"}) {
    EXPECT_THAT(fit.out, HasSubstr(group));
  }
  // In that order, and the details (the selection rule) below the options.
  EXPECT_LT(fit.out.find("\nInput:\n"), fit.out.find("\nModel:\n"));
  EXPECT_LT(fit.out.find("\nModel:\n"), fit.out.find("\nOutput:\n"));
  EXPECT_LT(fit.out.find("\nOutput:\n"), fit.out.find("The recommended model is"));
  EXPECT_THAT(Run("tune --help").out, HasSubstr("\nTuning:\n"));
  EXPECT_THAT(Run("batch --help").out, HasSubstr("\nExport:\n"));
}

TEST_F(Cli, UnknownOptionIsAUsageError) {
  const Result r = Run("data info x.csv --bogus");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("--bogus"));
}

TEST_F(Cli, SimulatedRecordingReadsBackAndMatchesTheModel) {
  Write("model.json", kPaperModel);
  const Result r =
      Run("simulate --model model.json --signal steps --Ts 0.001 --duration 2 --levels 0:5 "
          "--hold 0.2 --seed 3 --out data.csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto data = identune::ident::ReadCsv(folder_ / "data.csv");
  ASSERT_EQ(data.size(), 2001u);
  EXPECT_NEAR(data.Ts(), 0.001, 1e-12);
  const identune::analysis::SampledPlant plant(
      identune::analysis::TransferFunction({1778}, {1, 81.15, 1813}, 0.0188), 0.001);
  const auto y = identune::analysis::Simulate(plant, data.u());
  for (std::size_t k = 0; k < y.size(); ++k) {
    // Shortest round-trip text: the samples read back bit-identical to the simulation.
    ASSERT_EQ(data.y()[k], y[k]) << k;
  }
  for (const double u : data.u()) {
    ASSERT_GE(u, 0.0);
    ASSERT_LE(u, 5.0);
  }
}

TEST_F(Cli, SimulateIsReproducibleForTheSameSeed) {
  Write("model.json", kPaperModel);
  const std::string args =
      "simulate --model model.json --signal prbs --duration 1 --noise-sd 0.02 --seed 9";
  ASSERT_EQ(Run(args + " --out a.csv").exit_code, 0);
  ASSERT_EQ(Run(args + " --out b.csv").exit_code, 0);
  EXPECT_EQ(Slurp(folder_ / "a.csv"), Slurp(folder_ / "b.csv"));
}

TEST_F(Cli, SimulateDrivesModelWithARecordedInput) {
  Write("model.json", R"({"num": [2], "den": [0.5, 1]})");
  std::string csv = "time,u\n";
  for (int k = 0; k < 50; ++k) csv += std::to_string(k * 0.01) + "," + (k >= 10 ? "1" : "0") + "\n";
  Write("input.csv", csv);
  const Result r = Run("simulate --model model.json --signal input.csv --out out.csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto data = identune::ident::ReadCsv(folder_ / "out.csv");
  // Step of 1 at t = 0.1 s into 2/(0.5 s + 1): y(0.49) = 2 (1 - e^(-0.39/0.5)).
  EXPECT_NEAR(data.y().back(), 2.0 * (1.0 - std::exp(-0.39 / 0.5)), 1e-9);
}

TEST_F(Cli, SimulateDrivesTheLinearPartThroughTheInputOffsetAndDeadZone) {
  // v = dz(u - 0.5) with thresholds -1, 1: u = 1.2 (w = 0.7) stays inside the dead zone,
  // u = 3.5 gives v = 3.5 - 0.5 - 1 = 2.
  Write(
      "model.json",
      R"({"num": [2], "den": [0.5, 1], "input": {"offset": 0.5, "deadzone": {"lower": -1, "upper": 1}}})");
  std::string csv = "time,u\n";
  for (int k = 0; k < 50; ++k) {
    csv += std::to_string(k * 0.01) + "," + (k < 10 ? "0" : k < 30 ? "1.2" : "3.5") + "\n";
  }
  Write("input.csv", csv);
  const Result r = Run("simulate --model model.json --signal input.csv --out out.csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto data = identune::ident::ReadCsv(folder_ / "out.csv");
  for (std::size_t k = 0; k <= 30; ++k) EXPECT_EQ(data.y()[k], 0.0) << k;
  // A step of 2 at t = 0.30 s into 2/(0.5 s + 1): y(0.49) = 4 (1 - e^(-0.19/0.5)).
  EXPECT_NEAR(data.y().back(), 4.0 * (1.0 - std::exp(-0.19 / 0.5)), 1e-9);
}

TEST_F(Cli, SimulateIntegratesTheInputMinusItsOffset) {
  // 2 (u - 0.25)/s under ZOH: y[49] = 2 Ts sum_(j<49) (u_j - 0.25) = 0.02 (10 (-0.25) + 39 (0.75)).
  Write("model.json", R"({"num": [2], "den": [1, 0], "input": {"offset": 0.25}})");
  std::string csv = "time,u\n";
  for (int k = 0; k < 50; ++k) csv += std::to_string(k * 0.01) + "," + (k >= 10 ? "1" : "0") + "\n";
  Write("input.csv", csv);
  const Result r = Run("simulate --model model.json --signal input.csv --out out.csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto data = identune::ident::ReadCsv(folder_ / "out.csv");
  EXPECT_NEAR(data.y().back(), 0.535, 1e-12);
  EXPECT_NEAR(data.y()[10], -0.05, 1e-12);
}

TEST_F(Cli, ModelsFileSelectsByIndexWhereTwoEntriesShareAnOrder) {
  // P1D and P1DI both have order 1: "selected_model" names the integrating one, --order 1
  // takes the first entry of that order.
  Write("models.json", R"({"models": [
      {"order": 1, "structure": "P1D", "num": [1], "den": [1, 1], "delay_s": 0},
      {"order": 1, "structure": "P1DI", "num": [2], "den": [1, 1, 0], "delay_s": 0}],
    "selected_order": 1, "selected_structure": "P1DI", "selected_model": 1})");
  std::string csv = "time,u\n";
  for (int k = 0; k < 400; ++k) csv += std::to_string(k * 0.01) + ",1\n";
  Write("input.csv", csv);
  ASSERT_EQ(Run("simulate --model models.json --signal input.csv --out i.csv").exit_code, 0);
  ASSERT_EQ(Run("simulate --model models.json --order 1 --signal input.csv --out l.csv").exit_code,
            0);
  // 2/(s (s + 1)) ramps at 2 per second once settled; 1/(s + 1) settles at 1.
  const double t = 3.99;
  EXPECT_NEAR(identune::ident::ReadCsv(folder_ / "i.csv").y().back(),
              2.0 * (t - 1.0 + std::exp(-t)), 1e-9);
  EXPECT_NEAR(identune::ident::ReadCsv(folder_ / "l.csv").y().back(), 1.0 - std::exp(-t), 1e-9);
}

// Issue 25: on a position staircase the all-pole candidates' poles run off to their caps
// (the former ten-minute fit, whose NaN residuals filled 180 KB of Ceres log): every fit
// ends, nothing of the solver reaches the terminal, and the integrating model is chosen.
TEST_F(Cli, FitsOfStructuresThatCannotDescribeTheDataEndQuietly) {
  identune::testing::WriteCsv(identune::testing::PositionStaircase(2),
                              (folder_ / "position.csv").string());
  const Result r = Run("fit position.csv --structures P3D,P1DI --out models.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_THAT(r.out, HasSubstr("P1DI (recommended)"));
  const Result automatic = Run("fit position.csv --json");
  ASSERT_EQ(automatic.exit_code, 0) << automatic.err;
  EXPECT_EQ(automatic.err, "");
  EXPECT_EQ(nlohmann::json::parse(automatic.out)["selected_structure"], "P1DI");
  // Asked for, the solver's log is there (glog's lines name their source file).
  const Result verbose = Run("--verbose fit position.csv --json");
  ASSERT_EQ(verbose.exit_code, 0) << verbose.err;
  EXPECT_THAT(verbose.err, HasSubstr(".cc:"));
}

TEST_F(Cli, FitAutoAddsTheIntegratorsForAPositionRecordingAndRunTunesIt) {
  // Voltage to position: 16 e^(-0.012 s)/(s (s + 20)) behind an input offset of 0.3 V, i.e.
  // K 0.8, tau 0.05 s; simulate makes the recording through the model's input map.
  Write("p1di.json",
        R"({"num": [16], "den": [1, 20, 0], "delay_s": 0.012, "input": {"offset": 0.3}})");
  ASSERT_EQ(Run("simulate --model p1di.json --signal steps --levels -2:2 --hold 0.5 --Ts 0.001 "
                "--duration 20 --noise-sd 0.01 --seed 4 --out pos.csv")
                .exit_code,
            0);
  const Result r = Run("fit pos.csv --out models.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("ramps under constant input"));
  EXPECT_THAT(r.out, HasSubstr("recording 1: initial output"));
  const nlohmann::json m = nlohmann::json::parse(Slurp(folder_ / "models.json"));
  // auto: P1D..P3D and P0DI..P2DI, each also behind a dead zone (the input holds levels
  // near 0 and beyond); each candidate either fitted or screened out with its reason.
  std::set<std::string> linear, zoned;
  for (const nlohmann::json& model : m["models"]) {
    (model["input"].contains("deadzone") ? zoned : linear).insert(model["structure"]);
  }
  for (const nlohmann::json& out : m["screened_out"]) {
    EXPECT_FALSE(out["reason"].get<std::string>().empty());
    (out["deadzone"].get<bool>() ? zoned : linear).insert(out["structure"]);
  }
  const std::set<std::string> all = {"P1D", "P2D", "P3D", "P0DI", "P1DI", "P2DI"};
  EXPECT_EQ(linear, all);
  EXPECT_EQ(zoned, all);
  EXPECT_EQ(m["selected_structure"], "P1DI");
  const nlohmann::json& best = m["models"][m["selected_model"].get<std::size_t>()];
  // Noise 0.01 on a 10^4-sample estimation part: the parameters within a few percent.
  EXPECT_NEAR(best["input"]["offset"].get<double>(), 0.3, 0.003);
  EXPECT_NEAR(best["parameters"]["K"].get<double>(), 0.8, 0.01);
  EXPECT_NEAR(best["parameters"]["tau"].get<double>(), 0.05, 0.0025);
  EXPECT_NEAR(best["delay_s"].get<double>(), 0.012, 0.001);
  // --orders keeps to the all-pole structures (with and without the dead zone).
  const Result o = Run("fit pos.csv --orders 1,2 --deadzone none --json");
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_EQ(nlohmann::json::parse(o.out)["models"].size(), 2U);
  // The main job tunes the integrating model (its bounds from Eq. 15).
  const Result run = Run("run pos.csv --out out --generations 30 --horizon-s 1");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.out, HasSubstr("selected model: P1DI"));
}

TEST_F(Cli, FitAutoAddsADeadZoneForAStickyMotorAndRunExportsItsCompensator) {
  // A geared motor, 100 RPM/V, tau 0.3 s, theta 30 ms, that does not move for u in
  // [-1.6, 2.2] V: a staircase over [-8.8, 8.8] V, 3 s per level, at 10 ms.
  Write("motor.json", R"({"num": [333.333333], "den": [1, 3.33333333], "delay_s": 0.03,
                          "input": {"deadzone": {"lower": -1.6, "upper": 2.2}}})");
  ASSERT_EQ(Run("simulate --model motor.json --signal steps --levels=-8.8:8.8 --hold 3 --Ts 0.01 "
                "--duration 120 --noise-sd 5 --seed 5 --out motor.csv")
                .exit_code,
            0);
  const Result info = Run("data info motor.csv");
  EXPECT_THAT(info.out, HasSubstr("does not move for u between about -1.6 and 2.2"));
  // Orders 1 and 2 (P3D behind a dead zone costs most of the time under the sanitizers).
  const Result r = Run("fit motor.csv --orders 1,2 --out models.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("P1D + dead zone (recommended)"));
  const nlohmann::json m = nlohmann::json::parse(Slurp(folder_ / "models.json"));
  EXPECT_EQ(m["models"].size(), 4U);  // P1D and P2D, each with and without the zone
  EXPECT_EQ(m["selected_structure"], "P1D");
  EXPECT_EQ(m["selected_key"], "P1D+DZ");
  const nlohmann::json& best = m["models"][m["selected_model"].get<std::size_t>()];
  const nlohmann::json& zone = best["input"]["deadzone"];
  // 8400 estimation samples with noise 5 RPM: thresholds within 0.05 V, K within 2 %.
  EXPECT_NEAR(zone["lower"].get<double>(), -1.6, 0.05);
  EXPECT_NEAR(zone["upper"].get<double>(), 2.2, 0.05);
  EXPECT_FALSE(zone["assumed_symmetric"].get<bool>());
  EXPECT_DOUBLE_EQ(best["parameters"]["c_lo"].get<double>(), zone["lower"].get<double>());
  EXPECT_GT(best["stddev"]["c_hi"].get<double>(), 0.0);
  EXPECT_NEAR(best["parameters"]["K"].get<double>(), 100.0, 2.0);
  EXPECT_NEAR(best["delay_s"].get<double>(), 0.03, 0.005);
  EXPECT_GT(best["fit_percent"]["validation"].get<double>(), 95.0);
  // The static characteristic: the model's curve is dz(u) with the fitted thresholds, and
  // each settled hold lies on the generating dz(u) within the noise of its mean.
  const nlohmann::json& sc = m["static_characteristic"];
  ASSERT_TRUE(sc.is_object());
  const double lo = zone["lower"].get<double>(), hi = zone["upper"].get<double>();
  for (std::size_t i = 0; i < sc["u"].size(); ++i) {
    const double u = sc["u"][i].get<double>();
    EXPECT_DOUBLE_EQ(sc["v"][i].get<double>(), u > hi ? u - hi : (u < lo ? u - lo : 0.0)) << u;
  }
  ASSERT_GE(sc["points"]["u"].size(), 30U);
  for (std::size_t i = 0; i < sc["points"]["u"].size(); ++i) {
    const double u = sc["points"]["u"][i].get<double>();
    const double v = u > 2.2 ? u - 2.2 : (u < -1.6 ? u + 1.6 : 0.0);
    EXPECT_NEAR(sc["points"]["v"][i].get<double>(), v, 0.05) << u;
  }
  EXPECT_THAT(m["frequency_response"]["empirical"]["input"].get<std::string>(),
              HasSubstr("v = dz(u)"));
  // --deadzone none: the linear candidates only, and a far worse fit.
  const Result none = Run("fit motor.csv --orders 1,2 --deadzone none --json");
  ASSERT_EQ(none.exit_code, 0) << none.err;
  const nlohmann::json n = nlohmann::json::parse(none.out);
  EXPECT_EQ(n["models"].size(), 2U);
  EXPECT_LT(n["models"][n["selected_model"].get<std::size_t>()]["fit_percent"]["validation"]
                .get<double>(),
            90.0);
  // The main job tunes through the zone and exports the compensator.
  const Result run = Run("run motor.csv --orders 1 --out out --generations 20 --horizon-s 2");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.out, HasSubstr("selected model: P1D + dead zone"));
  EXPECT_THAT(Slurp(folder_ / "out/pid_gains.h"), HasSubstr("dead-zone compensator"));
  // Actuator limits inside the zone: no command could move the motor.
  const Result narrow = Run("export out/gains.json --umin -1 --umax 2 --out narrow.h");
  EXPECT_EQ(narrow.exit_code, 2);
  EXPECT_THAT(narrow.err, HasSubstr("is wider than the actuator range [-1, 2]"));
  EXPECT_FALSE(std::filesystem::exists(folder_ / "narrow.h"));
}

TEST_F(Cli, FitAssumesASymmetricZoneWhereTheDataReachOneSideAndRefusesAZoneNeverEntered) {
  Write("motor.json", R"({"num": [333.333333], "den": [1, 3.33333333], "delay_s": 0.03,
                          "input": {"deadzone": {"lower": -2.0, "upper": 2.0}}})");
  ASSERT_EQ(Run("simulate --model motor.json --signal steps --levels=0:8.8 --hold 3 --Ts 0.01 "
                "--duration 150 --noise-sd 5 --seed 6 --out forward.csv")
                .exit_code,
            0);
  const Result r = Run("fit forward.csv --deadzone asymmetric --orders 1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json m = nlohmann::json::parse(r.out);
  const nlohmann::json& zone = m["models"][0]["input"]["deadzone"];
  EXPECT_TRUE(zone["assumed_symmetric"].get<bool>());
  EXPECT_NEAR(zone["upper"].get<double>(), 2.0, 0.05);
  EXPECT_DOUBLE_EQ(zone["lower"].get<double>(), -zone["upper"].get<double>());
  EXPECT_THAT(m["models"][0]["solver"]["deadzone"].get<std::string>(),
              HasSubstr("assumed symmetric (c_lo = -c_hi)"));
  // An APRBS between 2.9 and 4.7 V never comes near 0: auto adds no zone, and asking for
  // one is refused (its threshold would trade with the output offset).
  ASSERT_EQ(Run("simulate --model motor.json --signal steps --levels 2.9:4.7 --hold 1 --Ts 0.01 "
                "--duration 60 --noise-sd 2 --seed 7 --out aprbs.csv")
                .exit_code,
            0);
  const Result a = Run("fit aprbs.csv --json");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const nlohmann::json aprbs = nlohmann::json::parse(a.out);
  for (const nlohmann::json& model : aprbs["models"]) {
    EXPECT_FALSE(model["input"].contains("deadzone")) << model["structure"];
  }
  for (const nlohmann::json& out : aprbs["screened_out"]) EXPECT_FALSE(out["deadzone"].get<bool>());
  EXPECT_EQ(aprbs["selected_structure"], "P1D");
  const Result asked = Run("fit aprbs.csv --deadzone symmetric --orders 1");
  EXPECT_EQ(asked.exit_code, 2);
  EXPECT_THAT(asked.err, HasSubstr("aprbs.csv: the estimation input [2.9"));
  EXPECT_THAT(asked.err, HasSubstr("never enters a dead zone"));
}

TEST_F(Cli, FitsAnIntegratingDriveBehindItsStictionAndTunesIt) {
  // Voltage to position, 16 e^(-0.012 s)/(s (s + 20)) (K 0.8, tau 0.05 s), holding still for
  // u in [-0.5, 1.4] V: the zone about u0 0.3 V.
  Write("stick.json", R"({"num": [16], "den": [1, 20, 0], "delay_s": 0.012,
                          "input": {"offset": 0.3, "deadzone": {"lower": -0.8, "upper": 1.1}}})");
  ASSERT_EQ(Run("simulate --model stick.json --signal steps --levels=-4:4 --hold 0.25 --Ts 0.001 "
                "--duration 20 --noise-sd 0.002 --seed 8 --out stick.csv")
                .exit_code,
            0);
  const Result r = Run("fit stick.csv --structures P1DI --deadzone asymmetric --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json m = nlohmann::json::parse(r.out);
  ASSERT_EQ(m["models"].size(), 1U);
  const nlohmann::json& input = m["models"][0]["input"];
  // The zone's edges in u within 0.01 V; u0 is its centre (the thresholds symmetric about it).
  const double u0 = input["offset"].get<double>();
  EXPECT_NEAR(u0 + input["deadzone"]["lower"].get<double>(), -0.5, 0.01);
  EXPECT_NEAR(u0 + input["deadzone"]["upper"].get<double>(), 1.4, 0.01);
  EXPECT_NEAR(m["models"][0]["parameters"]["K"].get<double>(), 0.8, 0.01);
  const Result run =
      Run("run stick.csv --structures P1DI --deadzone asymmetric --out out "
          "--generations 20 --horizon-s 1");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.out, HasSubstr("selected model: P1DI + dead zone"));
}

TEST_F(Cli, FitRefusesAnUnknownStructure) {
  const Result r = Run("fit d.csv --structures P2D,P4D");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("'P4D' is not auto or a structure"));
}

TEST_F(Cli, BadModelFileIsInvalidInputNamingTheFileAndLeavesNoOutput) {
  Write("model.json", R"({"num": [1], "den": [0, 1, 2]})");
  const Result r = Run("simulate --model model.json --signal steps --out data.csv");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("model.json: denominator leading coefficient is 0"));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_THAT(Listing(), ::testing::ElementsAre("model.json"));
}

TEST_F(Cli, ModelFileWithUnknownKeyOrTextCoefficientIsRefused) {
  Write("a.json", R"({"num": [1], "den": [1, 1], "theta": 0.1})");
  Write("b.json", R"({"num": ["x"], "den": [1, 1]})");
  Write("c.json", "{\"num\": [1],\n \"den\": [1 1]}");
  const Result a = Run("simulate --model a.json --signal steps --out o.csv");
  EXPECT_EQ(a.exit_code, 2);
  EXPECT_THAT(a.err, HasSubstr("a.json: unknown key 'theta' (expected num, den, delay_s, input)"));
  const Result b = Run("simulate --model b.json --signal steps --out o.csv");
  EXPECT_EQ(b.exit_code, 2);
  EXPECT_THAT(b.err, HasSubstr("b.json: key 'num'[0]: \"x\" is not a number"));
  const Result c = Run("simulate --model c.json --signal steps --out o.csv");
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_THAT(c.err, HasSubstr("c.json:2:12: not valid JSON"));
}

TEST_F(Cli, OutOfRangeOptionIsAUsageError) {
  Write("model.json", kPaperModel);
  const Result r = Run("simulate --model model.json --signal steps --Ts -1 --out o.csv");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("--Ts: must be > 0, got -1"));
  const Result levels = Run("simulate --model model.json --signal steps --levels 5:1 --out o.csv");
  EXPECT_EQ(levels.exit_code, 1);
  EXPECT_THAT(levels.err, HasSubstr("'5:1' is not LOW:HIGH"));
}

TEST_F(Cli, UnwritableOutputIsReportedAndLeavesNoTemporaryFile) {
  Write("model.json", kPaperModel);
  const Result r = Run("simulate --model model.json --signal steps --out missing/data.csv");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("missing/data.csv: cannot"));
  EXPECT_THAT(Listing(), ::testing::ElementsAre("model.json"));
}

TEST_F(Cli, DataInfoSummarisesARecording) {
  Write("model.json", kPaperModel);
  ASSERT_EQ(Run("simulate --model model.json --signal steps --duration 5 --out d.csv").exit_code,
            0);
  const Result r = Run("data info d.csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("d.csv: 5001 samples, Ts 0.001 s (1000 Hz), duration 5 s"));
  EXPECT_THAT(r.out, HasSubstr("input"));
}

TEST_F(Cli, DataInfoOnMissingFileIsInvalidInput) {
  const Result r = Run("data info nothing.csv");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("nothing.csv"));
}

TEST_F(Cli, DataInfoNamesFileLineAndColumnOfABadCell) {
  std::string csv = "time,u,y\n";
  for (int k = 0; k < 20; ++k) csv += std::to_string(k) + ",1," + (k == 7 ? "abc" : "2") + "\n";
  Write("bad.csv", csv);
  const Result r = Run("data info bad.csv");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("bad.csv:9: column 'y': 'abc' is not a number"));
  EXPECT_THAT(r.out, Not(HasSubstr("samples")));
}

TEST_F(Cli, FitRecommendsSecondOrderForThePaperRecordingAndWritesModelsJson) {
  Write("model.json", kPaperModel);
  ASSERT_EQ(Run("simulate --model model.json --signal steps --duration 6 --noise-sd 0.02 --seed 2 "
                "--out d.csv")
                .exit_code,
            0);
  const Result r = Run("fit d.csv --out models.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("P2D (recommended)"));
  EXPECT_THAT(r.out, HasSubstr("recommended: P2D"));
  const std::string json = Slurp(folder_ / "models.json");
  EXPECT_THAT(json, HasSubstr("\"selected_order\": 2"));
  EXPECT_THAT(json, HasSubstr("\"frequency_response\""));
  EXPECT_THAT(json, Not(HasSubstr("NaN")));
  // The keys of the model family beside the old ones: each entry's code, the recommended
  // entry by index and by code, and per-model series keyed by the order as before.
  const nlohmann::json parsed = nlohmann::json::parse(json);
  // auto's all-pole candidates come first, in order: their dead-zone forms are screened out
  // (the input never enters a zone about 0) and the integrating ones follow.
  ASSERT_GE(parsed["models"].size(), 3U);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(parsed["models"][i]["structure"], fmt::format("P{}D", i + 1));
    EXPECT_EQ(parsed["models"][i]["order"], i + 1);
    EXPECT_TRUE(parsed["models"][i]["input"].is_null());
  }
  EXPECT_EQ(parsed["selected_structure"], "P2D");
  EXPECT_EQ(parsed["selected_model"], 1);
  EXPECT_EQ(parsed["selected_key"], "2");
  EXPECT_EQ(parsed["selection_rule"], identune::ident::kSelectionRule);
  EXPECT_TRUE(parsed["recording"]["simulated"].contains("2"));
  EXPECT_TRUE(parsed["frequency_response"]["models"].contains("3"));
  // The file is a model for every command taking --model: its selected order by default.
  const Result s = Run("simulate --model models.json --signal prbs --duration 1 --out s.csv");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const Result s1 =
      Run("simulate --model models.json --order 1 --signal prbs --duration 1 --out s1.csv");
  EXPECT_EQ(s1.exit_code, 0) << s1.err;
  EXPECT_NE(Slurp(folder_ / "s.csv"), Slurp(folder_ / "s1.csv"));
}

TEST_F(Cli, ShippedRecordingsFrequencyResponseMatchesTheTruePlantWhereItIsReliable) {
  // datasets/paper-servo is Eq. 19's exact sampled response to steps plus noise: where the
  // written estimate has coherence >= 0.9 it must be within 1.5 dB and 15 degrees of that
  // plant's sampled response (the tolerance of tests/ident/spectral_analysis_test.cpp), and
  // the model comparison must say that order 2 explains it and order 1 does not.
  const Result r = Run("fit '" IDENTUNE_SOURCE_DIR "/datasets/paper-servo/data.csv' --out m.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("frequency response (Welch, 18 segments of 1024 samples"));
  const nlohmann::json fr = nlohmann::json::parse(Slurp(folder_ / "m.json"))["frequency_response"];
  const nlohmann::json& e = fr["empirical"];
  const identune::analysis::SampledPlant plant(
      identune::analysis::TransferFunction({1778.0}, {1.0, 81.15, 1813.0}, 0.0188), 0.001);
  int well_explained = 0, reliable = 0;
  for (std::size_t i = 0; i < e["frequency_rad_per_s"].size(); ++i) {
    const double w = e["frequency_rad_per_s"][i].get<double>();
    reliable += e["reliable"][i].get<bool>() ? 1 : 0;
    if (e["coherence"][i].get<double>() < 0.9) continue;
    ++well_explained;
    const std::complex<double> exact = plant.Evaluate(std::polar(1.0, w * 0.001));
    EXPECT_NEAR(e["magnitude_db"][i].get<double>(), 20.0 * std::log10(std::abs(exact)), 1.5) << w;
    // The written phase is unwrapped; Eq. 19's phase at these frequencies (< 200 rad/s,
    // about -400 degrees at most) is on the same branch.
    const double exact_deg = std::arg(exact) * 180.0 / M_PI;
    EXPECT_NEAR(std::remainder(e["phase_deg"][i].get<double>() - exact_deg, 360.0), 0.0, 15.0) << w;
  }
  EXPECT_GE(well_explained, 20);
  EXPECT_GE(reliable, well_explained);
  const nlohmann::json& agreement = fr["agreement"];
  EXPECT_EQ(agreement["2"]["reliable_bins"].get<int>(), reliable);
  EXPECT_GE(agreement["2"]["inside_band"].get<int>(), reliable / 2);
  EXPECT_LE(agreement["1"]["inside_band"].get<int>(), reliable / 5);
  EXPECT_LT(agreement["2"]["rms_error_db"].get<double>(), 1.0);
  EXPECT_GT(agreement["1"]["rms_error_db"].get<double>(), 3.0);
  // The models' curves are their sampled responses (at Nyquist, z = -1), not G(j w).
  const nlohmann::json file = nlohmann::json::parse(Slurp(folder_ / "m.json"));
  const nlohmann::json& second = file["models"][1];
  ASSERT_EQ(second["order"].get<int>(), 2);
  const identune::analysis::TransferFunction g(second["num"].get<std::vector<double>>(),
                                               second["den"].get<std::vector<double>>(),
                                               second["delay_s"].get<double>());
  const nlohmann::json& w = fr["frequency_rad_per_s"];
  EXPECT_DOUBLE_EQ(w.back().get<double>(), M_PI / 0.001);
  EXPECT_NEAR(
      fr["models"]["2"]["magnitude_db"].back().get<double>(),
      20.0 * std::log10(std::abs(identune::analysis::SampledPlant(g, 0.001).Evaluate(-1.0))), 1e-9);
}

TEST_F(Cli, ALongRecordsModelsFileCarriesDecimatedSeriesAndFullRecordStatistics) {
  // 40 001 samples: the series for the report are every 11th sample (at most 4000 points),
  // the recorded ones exactly and the model's simulation at those samples; the statistics
  // are the whole record's. Independent check of the simulated series: the model file's
  // P1D driven by the recorded input through `simulate`, from rest, plus the fitted offset.
  Write("paper.json", kPaperModel);
  ASSERT_EQ(Run("simulate --model paper.json --signal steps --duration 40 --noise-sd 0.02 "
                "--out long.csv")
                .exit_code,
            0);
  const Result fit = Run("fit long.csv --orders 1 --initial rest --out models.json");
  ASSERT_EQ(fit.exit_code, 0) << fit.err;
  const nlohmann::json m = nlohmann::json::parse(Slurp(folder_ / "models.json"));
  const nlohmann::json& rec = m["recording"];
  EXPECT_EQ(m["data"]["samples"], 40001);
  EXPECT_EQ(m["data"]["estimation_samples"], 28001);
  EXPECT_EQ(rec["stride"], 11);
  ASSERT_EQ(rec["y"].size(), 3637U);  // ceil(40001 / 11)
  const auto data = identune::ident::ReadCsv(folder_ / "long.csv");
  for (std::size_t i = 0; i < rec["y"].size(); ++i) {
    ASSERT_EQ(rec["y"][i].get<double>(), data.y()[11 * i]) << i;
    ASSERT_EQ(rec["u"][i].get<double>(), data.u()[11 * i]) << i;
  }
  ASSERT_EQ(Run("simulate --model models.json --signal long.csv --out model_y.csv").exit_code, 0);
  const auto model_y = identune::ident::ReadCsv(folder_ / "model_y.csv");
  const double offset = m["models"][0]["parameters"]["output_offset"].get<double>();
  const nlohmann::json& simulated = rec["simulated"]["1"];  // keyed by order for P1D..P3D
  ASSERT_EQ(simulated.size(), rec["y"].size());
  for (std::size_t i = 0; i < simulated.size(); ++i) {
    ASSERT_NEAR(simulated[i].get<double>(), model_y.y()[11 * i] + offset, 1e-9) << i;
  }
  // The estimation fit % is the whole estimation part's: recomputed from the 2546 decimated
  // points of that part it agrees only to the sampling error of a subsample.
  double error = 0.0, spread = 0.0, mean = 0.0;
  const std::size_t n = (28001 + 10) / 11;
  for (std::size_t i = 0; i < n; ++i) mean += data.y()[11 * i] / static_cast<double>(n);
  for (std::size_t i = 0; i < n; ++i) {
    error += std::pow(data.y()[11 * i] - simulated[i].get<double>(), 2);
    spread += std::pow(data.y()[11 * i] - mean, 2);
  }
  const double estimation = m["models"][0]["fit_percent"]["estimation"].get<double>();
  EXPECT_NEAR(100.0 * (1.0 - std::sqrt(error / spread)), estimation, 1.0);
}

TEST_F(Cli, FitJsonPrintsTheModelsFile) {
  Write("model.json", R"({"num": [3], "den": [0.05, 1], "delay_s": 0.01})");
  ASSERT_EQ(
      Run("simulate --model model.json --signal steps --duration 4 --noise-sd 0.01 --out d.csv")
          .exit_code,
      0);
  const Result r = Run("fit d.csv --orders 1 --json --robust-loss huber:0.05");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, StartsWith("{"));
  EXPECT_THAT(r.out, HasSubstr("\"order\": 1"));
}

TEST_F(Cli, FitOfAConstantInputIsInvalidInput) {
  std::string csv = "time,u,y\n";
  for (int k = 0; k < 200; ++k)
    csv += std::to_string(k * 0.01) + ",1," + std::to_string(k % 3) + "\n";
  Write("flat.csv", csv);
  const Result r = Run("fit flat.csv");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("the input never changes"));
}

TEST_F(Cli, FitOfARecordShorterThanTheDeadtimeScanIsInvalidInput) {
  Write("model.json", kPaperModel);
  ASSERT_EQ(Run("simulate --model model.json --signal steps --duration 0.5 --hold 0.05 --out d.csv")
                .exit_code,
            0);
  const Result r = Run("fit d.csv --max-delay-s 0.5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("too short for a deadtime scan"));
}

TEST_F(Cli, FitRejectsBadRobustLossAndOrders) {
  Write("d.csv", "time,u,y\n0,0,0\n");
  EXPECT_EQ(Run("fit d.csv --robust-loss tukey:1").exit_code, 1);
  EXPECT_EQ(Run("fit d.csv --orders 4").exit_code, 1);
  EXPECT_EQ(Run("fit d.csv --validation-fraction 0.95").exit_code, 1);
}

TEST_F(Cli, ModelsFileWithoutTheRequestedOrderIsInvalidInput) {
  Write(
      "m.json",
      R"({"models": [{"order": 1, "num": [1], "den": [1, 1], "delay_s": 0}], "selected_order": 1})");
  const Result r = Run("simulate --model m.json --order 3 --signal steps --out o.csv");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("m.json: no model of order 3"));
}

TEST_F(Cli, AnalyzeThePaperLoopWithExactDeadtime) {
  Write("model.json", kPaperModel);
  Write("gains.json", R"({"Kp": 1.5396, "Ti": 0.5203, "Td": 0.01808, "b": 1.6685, "N": 10})");
  const Result r = Run("analyze --model model.json --pid gains.json --json --out analysis.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("\"stable\": true"));
  EXPECT_THAT(r.out, HasSubstr("\"Ms\""));
  EXPECT_THAT(r.out, HasSubstr("\"without_controller\""));
  EXPECT_EQ(Slurp(folder_ / "analysis.json"), r.out);
  const Result table = Run("analyze --model model.json --pid gains.json");
  EXPECT_THAT(table.out, HasSubstr("Nyquist: stable"));
  // Mks: the PID's high-frequency gain Kp (1 + N), the limit w -> inf of |C S|; the load
  // response on one line, its IE beside the -Ti/Kp it tends to.
  const nlohmann::json a = nlohmann::json::parse(r.out);
  EXPECT_NEAR(a["loop"]["Mks"].get<double>(), 1.5396 * 11.0, 1e-9);
  EXPECT_TRUE(a["load_response"]["series"]["y"].is_array());
  EXPECT_THAT(table.out, HasSubstr(", Mks 16.9356 at w -> inf\n"));
  EXPECT_THAT(table.out, HasSubstr("  load step at the plant input (1 from t = 0, r = 0): ISE "));
  EXPECT_THAT(table.out, HasSubstr(" (-Ti/Kp -0.337945), peak |y| "));
}

TEST_F(Cli, AnalyzeFollowsAReferenceProfile) {
  Write("model.json", kPaperModel);
  Write("gains.json", R"({"Kp": 1.5396, "Ti": 0.5203, "Td": 0.01808, "b": 1.6685, "N": 10})");
  std::string csv = "time,r\n";
  for (int k = 0; k < 500; ++k) csv += fmt::format("{},{}\n", k * 0.001, k < 250 ? 0.0 : 2.0);
  Write("ref.csv", csv);
  const Result r = Run("analyze --model model.json --pid gains.json --reference ref.csv --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("\"ise\""));
  // The summary names the profile and its length (500 samples at 1 ms), not a unit step.
  const Result text = Run("analyze --model model.json --pid gains.json --reference ref.csv");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("reference profile ref.csv, Ts 0.001 s, 0.5 s:"));
  EXPECT_THAT(text.out, Not(HasSubstr("unit step")));
  Write("ref2.csv",
        "time,r\n0,1\n0.01,1\n0.02,1\n0.03,1\n0.04,1\n0.05,1\n0.06,1\n0.07,1\n0.08,1\n0.09,1\n0.1,"
        "1\n");
  const Result bad = Run("analyze --model model.json --pid gains.json --reference ref2.csv");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("ref2.csv: sample time 0.01 s differs from --Ts 0.001 s"));
}

TEST_F(Cli, AnalyzeAnalysesTheSampledLoopOnlyWhenAskedTo) {
  // --Ts alone sets the simulated loop's sample time; --sampled adds the sampled loop's
  // analysis at that Ts, and says so in the table and the help.
  Write("model.json", kPaperModel);
  Write("gains.json", R"({"Kp": 1.5396, "Ti": 0.5203, "Td": 0.01808, "b": 1.6685, "N": 10})");
  const Result plain = Run("analyze --model model.json --pid gains.json --Ts 0.002 --json");
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_EQ(nlohmann::json::parse(plain.out)["sampled_loop"], nullptr);
  const Result sampled =
      Run("analyze --model model.json --pid gains.json --Ts 0.002 --sampled --json");
  ASSERT_EQ(sampled.exit_code, 0) << sampled.err;
  const nlohmann::json a = nlohmann::json::parse(sampled.out);
  ASSERT_TRUE(a["sampled_loop"].is_object());
  // The paper's loop is stable sampled at 2 ms too, and sampling adds phase lag, so its Ms
  // exceeds the continuous loop's (Astrom & Wittenmark, Computer-Controlled Systems, ch. 7:
  // the ZOH acts as a delay of about Ts/2).
  EXPECT_TRUE(a["sampled_loop"]["stable"].get<bool>());
  EXPECT_GT(a["sampled_loop"]["Ms"].get<double>(), a["loop"]["Ms"].get<double>());
  // The sampled controller's gain is bounded at the Nyquist frequency, below Kp (1 + N).
  EXPECT_LT(a["sampled_loop"]["Mks"].get<double>(), a["loop"]["Mks"].get<double>());
  const Result text = Run("analyze --model model.json --pid gains.json --Ts 0.002 --sampled");
  EXPECT_THAT(text.out, HasSubstr("sampled loop (Ts 0.002 s"));
  EXPECT_THAT(text.out, HasSubstr("Mks 11.5606 at 1570.8 rad/s; gain margin"));
  EXPECT_THAT(Run("analyze --model model.json --pid gains.json --Ts 0.002").out,
              Not(HasSubstr("sampled loop")));
  const Result alone = Run("analyze --model model.json --sampled");
  EXPECT_EQ(alone.exit_code, 1);
  EXPECT_THAT(alone.err, HasSubstr("--pid"));
  EXPECT_THAT(Run("analyze --help").out, HasSubstr("--sampled"));
}

TEST_F(Cli, AnalyzeRefusesInvalidGainsNamingTheFileAndKey) {
  Write("model.json", kPaperModel);
  Write("ti.json", R"({"Kp": 1, "Ti": 0})");
  Write("key.json", R"({"Kp": 1, "Ti": 1, "Tv": 2})");
  Write("lim.json", R"({"Kp": 1, "Ti": 1, "umin": 3, "umax": 1})");
  const Result ti = Run("analyze --model model.json --pid ti.json");
  EXPECT_EQ(ti.exit_code, 2);
  EXPECT_THAT(ti.err, HasSubstr("ti.json: Ti 0 s is not positive"));
  const Result key = Run("analyze --model model.json --pid key.json");
  EXPECT_EQ(key.exit_code, 2);
  EXPECT_THAT(key.err, HasSubstr("key.json: unknown key 'Tv'"));
  const Result lim = Run("analyze --model model.json --pid lim.json");
  EXPECT_EQ(lim.exit_code, 2);
  EXPECT_THAT(lim.err, HasSubstr("lim.json: umin 3 is not below umax 1"));
}

}  // namespace

namespace {

nlohmann::json ParseFile(const fs::path& path) { return nlohmann::json::parse(Slurp(path)); }

// Ms of the loop a gains.json describes on `model`, from the library's exact analysis.
double AnalysedMs(const nlohmann::json& gains, const identune::analysis::TransferFunction& g) {
  const identune::design::PidGains pid(gains["Kp"].get<double>(), gains["Ti"].get<double>(),
                                       gains["Td"].get<double>(), gains["b"].get<double>(),
                                       gains["N"].get<double>());
  return identune::analysis::AnalyzeLoop(identune::analysis::Series(pid.Feedback(), g)).peaks.Ms;
}

TEST_F(Cli, TuneThePaperPlantWritesGainsThatAnalyzeReads) {
  Write("model.json", kPaperModel);
  const Result r = Run("tune --model model.json --horizon-s 1 --compare-paper --out gains.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("Ziegler-Nichols"));
  EXPECT_THAT(r.out, HasSubstr("AMIGO"));
  EXPECT_THAT(r.out, HasSubstr("paper Table 3"));
  EXPECT_TRUE(r.err.empty()) << r.err;  // stderr is not a terminal: no progress bar
  const nlohmann::json gains = ParseFile(folder_ / "gains.json");
  EXPECT_LE(gains["Ms"].get<double>(), 1.4);
  EXPECT_EQ(gains["ga"]["population"], 100);
  EXPECT_EQ(gains["ga"]["history"].size(), 201u);
  EXPECT_EQ(gains["ms_limit"], 1.4);
  const identune::analysis::TransferFunction paper({1778}, {1, 81.15, 1813}, 0.0188);
  EXPECT_NEAR(AnalysedMs(gains, paper), gains["Ms"].get<double>(), 1e-12);
  EXPECT_GT(gains["baselines"]["ziegler_nichols"]["Ms"].get<double>(), 1.4);
  EXPECT_THAT(Slurp(folder_ / "gains.json"), Not(HasSubstr("NaN")));
  const Result a = Run("analyze --model model.json --pid gains.json --json");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_NEAR(nlohmann::json::parse(a.out)["loop"]["Ms"].get<double>(), gains["Ms"].get<double>(),
              1e-12);
}

TEST_F(Cli, TuneIsByteIdenticalForOneAndTwoThreads) {
  Write("model.json", kPaperModel);
  ASSERT_EQ(Run("tune --model model.json --horizon-s 0.5 --generations 40 --threads 1 --out a.json")
                .exit_code,
            0);
  ASSERT_EQ(Run("tune --model model.json --horizon-s 0.5 --generations 40 --threads 2 --out b.json")
                .exit_code,
            0);
  EXPECT_EQ(Slurp(folder_ / "a.json"), Slurp(folder_ / "b.json"));
}

TEST_F(Cli, TuneWithAnInfeasibleLimitExitsThreeAndSaysWhatToRelax) {
  Write("unstable.json", R"({"num": [1], "den": [1, -1], "delay_s": 0.5})");
  const Result r =
      Run("tune --model unstable.json --ms 1.5 --kp-max 10 --ti-max 20 --td-max 2 --Ts 0.01 "
          "--horizon-s 5 --generations 20 --out gains.json");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_THAT(r.err, HasSubstr("no stable controller with Ms <= 1.5"));
  EXPECT_THAT(r.err, HasSubstr("relax --ms"));
  EXPECT_FALSE(fs::exists(folder_ / "gains.json"));
}

TEST_F(Cli, TuneRefusesOutOfRangeSettings) {
  Write("model.json", kPaperModel);
  for (const char* bad :
       {"--ms 0.5", "--population 1", "--Ts -1", "--selective-pressure 3", "--ms-loop discrete"}) {
    const Result r = Run(std::string("tune --model model.json ") + bad);
    EXPECT_EQ(r.exit_code, 1) << bad;
    EXPECT_THAT(r.err, HasSubstr(std::string(bad).substr(0, std::string(bad).find(' ')))) << bad;
  }
  // Unstable without phase crossover: neither Eq. 15 nor the time-scale defaults apply (an
  // integrator without delay now tunes with the latter: TuneAFirstOrderModel... below).
  Write("unstable.json", R"({"num": [1], "den": [1, -1]})");
  const Result r = Run("tune --model unstable.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("give --kp-max"));
}

TEST_F(Cli, RobustTuneHoldsTheLimitForEveryFittedOrder) {
  Write("model.json", kPaperModel);
  ASSERT_EQ(Run("simulate --model model.json --signal steps --duration 6 --noise-sd 0.02 --seed 2 "
                "--out d.csv")
                .exit_code,
            0);
  ASSERT_EQ(Run("fit d.csv --out models.json").exit_code, 0);
  const Result r =
      Run("tune --model models.json --robust --robust-samples 2 --horizon-s 0.5 --generations 60 "
          "--out gains.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("robust (max over 9 models)"));
  const nlohmann::json gains = ParseFile(folder_ / "gains.json");
  ASSERT_EQ(gains["per_model"].size(), 9u);  // orders 1-3 and two draws of each
  double worst = 0.0;
  for (const auto& m : gains["per_model"]) {
    const identune::analysis::TransferFunction g(m["num"].get<std::vector<double>>(),
                                                 m["den"].get<std::vector<double>>(),
                                                 m["delay_s"].get<double>());
    EXPECT_LE(AnalysedMs(gains, g), 1.4) << m["model"];
    EXPECT_TRUE(m["stable"].get<bool>());
    worst = std::max(worst, m["ise"].get<double>());
  }
  EXPECT_DOUBLE_EQ(gains["objective"]["ise"].get<double>(), worst);
}

// The controller a gains.json describes, with its measurement filter.
identune::design::PidGains FileGains(const nlohmann::json& gains) {
  const identune::design::PidGains pid(gains["Kp"].get<double>(), gains["Ti"].get<double>(),
                                       gains["Td"].get<double>(), gains["b"].get<double>(),
                                       gains["N"].get<double>());
  if (gains["filter_order"].get<int>() == 0) return pid;
  return pid.WithFilter({gains["filter_order"].get<int>(), gains["Tf"].get<double>()});
}

// max |C/(1 + G C)| over a dense log grid, from the two transfer functions evaluated
// directly (deadtime exact): an estimate of Mks independent of the loop analysis.
double GridMks(const identune::analysis::TransferFunction& g,
               const identune::analysis::TransferFunction& c) {
  double peak = 0.0;
  constexpr int kPoints = 200000;
  for (int k = 0; k <= kPoints; ++k) {
    const double w = std::pow(10.0, -3.0 + 8.0 * k / kPoints);  // 1e-3 .. 1e5 rad/s
    const std::complex<double> s(0.0, w);
    const std::complex<double> C = c.Evaluate(s);
    peak = std::max(peak, std::abs(C / (1.0 + g.Evaluate(s) * C)));
  }
  return peak;
}

constexpr double kMksLimit = 2.0;

TEST_F(Cli, TuneWithAFilterAnMksLimitAndTheLoadObjectiveWritesAndHoldsThem) {
  Write("model.json", kPaperModel);
  const Result r = Run(fmt::format(
      "tune --model model.json --filter 2 --mks {} --objective load-iae --population 30 "
      "--generations 30 --horizon-s 1 --out gains.json",
      kMksLimit));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("load-iae"));
  EXPECT_THAT(r.out, HasSubstr("filter order 2, Tf "));
  EXPECT_THAT(r.out, HasSubstr("every objective (nominal model): setpoint-ise "));
  EXPECT_THAT(r.out, HasSubstr(fmt::format("limit {}", kMksLimit)));
  const nlohmann::json gains = ParseFile(folder_ / "gains.json");
  EXPECT_EQ(gains["filter_order"], 2);
  ASSERT_TRUE(gains["Tf"].is_number());
  EXPECT_GT(gains["Tf"].get<double>(), 0.0);
  EXPECT_EQ(gains["bounds"]["Tf"].size(), 2u);
  EXPECT_EQ(gains["objective"]["name"], "load-iae");
  EXPECT_EQ(gains["mks_limit"], kMksLimit);
  EXPECT_TRUE(gains["mt_limit"].is_null());
  for (const char* key : {"setpoint_ise", "setpoint_iae", "load_iae", "load_ise", "load_ie"}) {
    EXPECT_TRUE(gains["objective"]["values"][key].is_number()) << key;
  }
  // One model: the objective's value is the nominal model's load IAE.
  EXPECT_NEAR(gains["objective"]["value"].get<double>(),
              gains["objective"]["values"]["load_iae"].get<double>(),
              1e-12 * gains["objective"]["value"].get<double>());
  EXPECT_EQ(gains["objective"]["ise"], gains["objective"]["values"]["setpoint_ise"]);
  EXPECT_EQ(gains["b"], 1.0) << "a load objective does not tune b";
  for (const char* key : {"Mt", "Mks", "values"}) {
    EXPECT_TRUE(gains["per_model"][0].contains(key)) << key;
    EXPECT_TRUE(gains["baselines"]["simc"].contains(key)) << key;
  }
  EXPECT_EQ(gains["baselines"]["simc"]["objective_value"],
            gains["baselines"]["simc"]["values"]["load_iae"]);

  // Mks <= the limit, on a grid of |C/(1+L)| of the plant and the file's controller.
  const identune::analysis::TransferFunction paper({1778}, {1, 81.15, 1813}, 0.0188);
  const identune::design::PidGains pid = FileGains(gains);
  const double grid = GridMks(paper, pid.Feedback());
  EXPECT_LE(grid, kMksLimit * (1.0 + 1e-9));
  EXPECT_LE(grid, gains["Mks"].get<double>() * (1.0 + 1e-9));
  EXPECT_GT(grid, gains["Mks"].get<double>() * (1.0 - 1e-4)) << "the grid finds the peak";
  // Without its filter the same gains would break the limit: the filter is what holds it.
  const identune::design::PidGains unfiltered(pid.Kp(), pid.Ti(), pid.Td(), pid.b(), pid.N());
  EXPECT_GT(GridMks(paper, unfiltered.Feedback()), kMksLimit);

  // analyze and export read the controller with its filter.
  const Result a = Run("analyze --model model.json --pid gains.json --json");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const nlohmann::json analysis = nlohmann::json::parse(a.out);
  EXPECT_NEAR(analysis["loop"]["Ms"].get<double>(), gains["Ms"].get<double>(), 1e-12);
  EXPECT_GT(std::abs(AnalysedMs(gains, paper) - gains["Ms"].get<double>()), 1e-6)
      << "the unfiltered loop's Ms differs, so analyze did see the filter";
  const Result e = Run("export gains.json --type double --format json --out e.json");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const nlohmann::json exported = ParseFile(folder_ / "e.json");
  const identune::design::PidCoefficients c =
      identune::design::Discretize(pid, gains["Ts"].get<double>());
  EXPECT_EQ(exported["coefficients"]["filter_order"], 2);
  EXPECT_EQ(exported["coefficients"]["f0"].get<double>(), c.f0);
  EXPECT_EQ(exported["coefficients"]["f1"].get<double>(), c.f1);
  EXPECT_EQ(exported["coefficients"]["f2"].get<double>(), c.f2);
  EXPECT_EQ(exported["coefficients"]["bd"].get<double>(), c.bd);
  EXPECT_EQ(exported["gains"]["Tf"], gains["Tf"]);
  const std::string lines = exported["provenance"]["lines"].dump();
  EXPECT_THAT(lines, HasSubstr("objective: load-iae "));
  EXPECT_THAT(lines, HasSubstr("measurement filter of order 2, Tf "));
}

// --N tune: N tuned with the gains (in (2, 100)) under an Mks limit, which the
// file's controller meets on a grid of |C/(1 + L)|; export runs that N; --N refuses a word
// other than tune, and a tuned N beside a measurement filter (usage errors, exit 1).
TEST_F(Cli, TuneWithATunedNHoldsTheMksLimitAndExportRunsIt) {
  Write("model.json", kPaperModel);
  const Result r =
      Run("tune --model model.json --N tune --mks 6 --population 30 --generations 30 "
          "--horizon-s 1 --out gains.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr(" (tuned)  (Ts 0.001 s)\n"));
  EXPECT_THAT(r.out, HasSubstr(", N (2, 100)\n"));
  const nlohmann::json gains = ParseFile(folder_ / "gains.json");
  EXPECT_EQ(gains["N_tuned"], true);
  EXPECT_NE(gains["N"].get<double>(), 10.0);
  EXPECT_EQ(gains["bounds"]["N"], nlohmann::json::parse("[2.0, 100.0]"));
  const identune::analysis::TransferFunction paper({1778}, {1, 81.15, 1813}, 0.0188);
  const identune::design::PidGains pid = FileGains(gains);
  EXPECT_LE(GridMks(paper, pid.Feedback()), 6.0 * (1.0 + 1e-9));
  const Result e = Run("export gains.json --type double --format json --out e.json");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const nlohmann::json exported = ParseFile(folder_ / "e.json");
  const identune::design::PidCoefficients c =
      identune::design::Discretize(pid, gains["Ts"].get<double>());
  EXPECT_EQ(exported["coefficients"]["ad"].get<double>(), c.ad);
  EXPECT_EQ(exported["coefficients"]["bd"].get<double>(), c.bd);

  const Result word = Run("tune --model model.json --N auto --out g2.json");
  EXPECT_EQ(word.exit_code, 1);
  EXPECT_THAT(word.err, HasSubstr("--N: 'auto' is neither a number nor 'tune'"));
  const Result filtered = Run("tune --model model.json --N tune --filter 2 --out g2.json");
  EXPECT_EQ(filtered.exit_code, 1);
  EXPECT_THAT(filtered.err, HasSubstr("--N: is tuned only without a measurement filter"));
  EXPECT_FALSE(fs::exists(folder_ / "g2.json"));
}

TEST_F(Cli, TheDefaultTuningPrintsAndExportsAsBefore) {
  Write("model.json", kPaperModel);
  const Result r =
      Run("tune --model model.json --population 30 --generations 30 --horizon-s 0.5 --out g.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* beyond : {"every objective", "Mks", "Tf", "trade-off", "load-"}) {
    EXPECT_THAT(r.out, Not(HasSubstr(beyond))) << beyond;
  }
  EXPECT_THAT(r.out, HasSubstr("  ISE "));
  EXPECT_THAT(r.out, HasSubstr(" N 10  (Ts 0.001 s)\n"));
  const Result e = Run("export g.json --format json --out e.json");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const nlohmann::json exported = ParseFile(folder_ / "e.json");
  EXPECT_FALSE(exported["coefficients"].contains("filter_order"));
  EXPECT_THAT(exported["provenance"]["lines"].dump(), HasSubstr("\"objective: ISE "));
}

TEST_F(Cli, TuneSweepsTheTradeoffFrontAroundItsOwnLimit) {
  Write("model.json", kPaperModel);
  const Result r =
      Run("tune --model model.json --tradeoff ms --tradeoff-points 3 --population 30 "
          "--generations 30 --horizon-s 0.5 --out gains.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("trade-off front (Ms limit, 3 points around 1.4):"));
  const nlohmann::json gains = ParseFile(folder_ / "gains.json");
  const nlohmann::json& front = gains["tradeoff"];
  EXPECT_EQ(front["limit"], "ms");
  ASSERT_EQ(front["points"].size(), 3u);
  // A factor 4 below and above the tuning's own Ms - 1 = 0.4 (design/tradeoff.h).
  const double limits[] = {1.1, 1.4, 2.6};
  for (int i = 0; i < 3; ++i) {
    const nlohmann::json& p = front["points"][i];
    EXPECT_NEAR(p["limit"].get<double>(), limits[i], 1e-12) << i;
    ASSERT_TRUE(p["feasible"].get<bool>()) << i;
    EXPECT_LE(p["Ms"].get<double>(), p["limit"].get<double>()) << i;
    for (const char* key : {"objective", "Mt", "Mks", "Kp", "Ti", "Td", "b", "filter_order"}) {
      EXPECT_FALSE(p[key].is_null()) << i << " " << key;
    }
  }
  // The middle point is the tuning itself: the same options, the same seed.
  EXPECT_EQ(front["points"][1]["Kp"], gains["Kp"]);
  EXPECT_EQ(front["points"][1]["objective"], gains["objective"]["value"]);
  EXPECT_EQ(front["chosen"]["limit"], 1.4);
  EXPECT_EQ(front["chosen"]["value"], gains["Ms"]);
  EXPECT_EQ(front["chosen"]["objective"], gains["objective"]["value"]);

  // Mks without --mks: from just above Mks's floor 1/|G(0)| (or a sixteenth of the tuned
  // Mks) up to the tuned controller's Mks, where the limit stops binding; no limit of its own.
  const Result m =
      Run("tune --model model.json --tradeoff mks --tradeoff-points 2 --population 30 "
          "--generations 30 --horizon-s 0.5 --out mks.json");
  ASSERT_EQ(m.exit_code, 0) << m.err;
  const nlohmann::json mks = ParseFile(folder_ / "mks.json");
  EXPECT_TRUE(mks["tradeoff"]["chosen"]["limit"].is_null());
  EXPECT_EQ(mks["tradeoff"]["chosen"]["value"], mks["Mks"]);
  const double center = mks["Mks"].get<double>();
  const nlohmann::json& plant = mks["model"];
  const double floor =
      std::abs(plant["den"].back().get<double>() / plant["num"].back().get<double>());
  const double lo = std::max(center / 16.0, 1.05 * floor);
  EXPECT_NEAR(mks["tradeoff"]["points"][0]["limit"].get<double>(), lo, 1e-12 * center);
  EXPECT_NEAR(mks["tradeoff"]["points"][1]["limit"].get<double>(), center, 1e-12 * center);
  for (const auto& p : mks["tradeoff"]["points"]) {
    if (p["feasible"].get<bool>()) {
      EXPECT_LE(p["Mks"].get<double>(), p["limit"].get<double>());
    }
  }
}

}  // namespace

namespace {

// The coefficient values of a generated header, in field order (Kp, b, bi, ad, bd, ao,
// umin, umax), parsed from its initialiser.
std::vector<std::string> HeaderLiterals(const std::string& header) {
  std::vector<std::string> out;
  const auto start = header.find("_PID_COEFFS = {");
  std::istringstream lines(header.substr(start));
  std::string line;
  std::getline(lines, line);
  while (std::getline(lines, line) && line.find("};") == std::string::npos) {
    const auto first = line.find_first_not_of(' ');
    const auto end = line.find_first_of(", ", first);
    out.push_back(line.substr(first, end - first));
  }
  return out;
}

TEST_F(Cli, RunWithoutArgumentsProducesEveryFileConsistently) {
  const Result r = Run("run --out out --horizon-s 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("selected model: P2D"));
  EXPECT_THAT(r.out, HasSubstr("report: "));
  for (const char* f : {"models.json", "gains.json", "analysis.json", "pid_gains.h",
                        "pid_gains.json", "report.html", "run.json"}) {
    EXPECT_TRUE(fs::exists(folder_ / "out" / f)) << f;
  }
  const nlohmann::json models = ParseFile(folder_ / "out/models.json");
  const nlohmann::json gains = ParseFile(folder_ / "out/gains.json");
  const nlohmann::json analysis = ParseFile(folder_ / "out/analysis.json");
  const nlohmann::json exported = ParseFile(folder_ / "out/pid_gains.json");
  const nlohmann::json run = ParseFile(folder_ / "out/run.json");
  // The recording was made from Eq. 19 with noise: the selected model is close to it.
  EXPECT_EQ(models["selected_order"], 2);
  const auto& order2 = models["models"][1];
  EXPECT_NEAR(order2["parameters"]["b0"].get<double>(), 1778, 0.01 * 1778);
  EXPECT_NEAR(order2["parameters"]["a1"].get<double>(), 81.15, 0.01 * 81.15);
  EXPECT_NEAR(order2["delay_s"].get<double>(), 0.0188, 0.0005);
  EXPECT_GT(order2["fit_percent"]["validation"].get<double>(), 95.0);
  // The Ms of the analysis is within the limit, and is the tuner's.
  EXPECT_LE(analysis["loop"]["Ms"].get<double>(), gains["ms_limit"].get<double>());
  EXPECT_NEAR(analysis["loop"]["Ms"].get<double>(), gains["Ms"].get<double>(), 1e-12);
  EXPECT_NE(analysis["sampled_loop"], nullptr);
  // The header holds the gains' discrete coefficients, as does pid_gains.json.
  const identune::design::PidGains g(gains["Kp"].get<double>(), gains["Ti"].get<double>(),
                                     gains["Td"].get<double>(), gains["b"].get<double>(),
                                     gains["N"].get<double>());
  const auto c = identune::design::Discretize(g, gains["Ts"].get<double>());
  const std::vector<std::string> literals = HeaderLiterals(Slurp(folder_ / "out/pid_gains.h"));
  ASSERT_EQ(literals.size(), 8u);
  const double expected[] = {c.Kp, c.b, c.bi, c.ad, c.bd, c.ao};
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(std::strtof(literals[i].c_str(), nullptr), static_cast<float>(expected[i])) << i;
  }
  EXPECT_EQ(literals[6], "-FLT_MAX");
  EXPECT_EQ(exported["coefficients"]["bi"].get<double>(),
            static_cast<double>(static_cast<float>(c.bi)));
  // The header compiles as strict C99.
  std::ofstream(folder_ / "use.c")
      << "#include \"out/pid_gains.h\"\nint main(void) { identune_pid_state s;\n"
         "  identune_pid_reset(&s, 0.0f);\n"
         "  return identune_pid_step(&IDENTUNE_PID_COEFFS, &s, 1.0f, 0.0f) > 0.0f ? 0 : 1; }\n";
  EXPECT_EQ(std::system(("cd '" + folder_.string() +
                         "' && cc -std=c99 -Wall -Wextra -Wpedantic -Wconversion -Werror use.c "
                         "-o use && ./use")
                            .c_str()),
            0);
  // run.json: the input's SHA-256 is the file's (checked with sha256sum), each step timed.
  const std::string digest = run["inputs"][0]["sha256"].get<std::string>();
  const std::string sums = folder_.string() + "/sum.txt";
  ASSERT_EQ(std::system(("sha256sum '" IDENTUNE_SOURCE_DIR "/datasets/paper-servo/data.csv' > '" +
                         sums + "'")
                            .c_str()),
            0);
  EXPECT_EQ(Slurp(sums).substr(0, 64), digest);
  EXPECT_EQ(run["steps"].size(), 6u);  // read, fit, tune, analyze, export, report
  EXPECT_THAT(run["command_line"].get<std::string>(), HasSubstr("run --out out"));
  // The report embeds the same files.
  const std::string report = Slurp(folder_ / "out/report.html");
  EXPECT_THAT(report, HasSubstr(R"(<script type="application/json" id="gains-data">)"));
  EXPECT_THAT(report, Not(HasSubstr("@MODELS@")));
}

TEST_F(Cli, RunWritesTheFilesTheSeparateCommandsWrite) {
  // `run` hands each result to the next in memory; its files are those of fit, tune,
  // analyze and export run one after the other on the files they write, byte for byte.
  ASSERT_EQ(Run("run --out out --generations 20 --horizon-s 0.5").exit_code, 0);
  const std::string in_sources = "cd '" IDENTUNE_SOURCE_DIR "' && '" IDENTUNE_EXE "' ";
  ASSERT_EQ(std::system((in_sources + "fit datasets/paper-servo/data.csv --out '" +
                         (folder_ / "models.json").string() + "' >/dev/null")
                            .c_str()),
            0);
  const Result tune =
      Run("tune --model models.json --order 2 --generations 20 --horizon-s 0.5 --out gains.json");
  ASSERT_EQ(tune.exit_code, 0) << tune.err;
  const double Ts = ParseFile(folder_ / "gains.json")["Ts"].get<double>();
  const Result analyze =
      Run(fmt::format("analyze --model models.json --order 2 --pid gains.json --Ts {} --sampled "
                      "--horizon-s 0.5 --out analysis.json",
                      Ts));
  ASSERT_EQ(analyze.exit_code, 0) << analyze.err;
  ASSERT_EQ(Run("export gains.json --out pid_gains.h").exit_code, 0);
  ASSERT_EQ(Run("export gains.json --format json --out pid_gains.json").exit_code, 0);
  for (const char* f :
       {"models.json", "gains.json", "analysis.json", "pid_gains.h", "pid_gains.json"}) {
    const std::string separate = Slurp(folder_ / f), composed = Slurp(folder_ / "out" / f);
    EXPECT_FALSE(separate.empty()) << f;
    EXPECT_TRUE(separate == composed) << f << " differs between run and the separate commands";
  }
}

TEST_F(Cli, RunTakesEveryOptionOfFitWithFitsMeaning) {
  // run declares fit's options by the same function (AddFitOptions): a robust loss and a
  // fixed initial condition give run the models.json that fit writes with them.
  const char* options = " --robust-loss huber:0.05 --initial rest --structures P2D";
  const Result run = Run(std::string("run --out out --generations 5 --horizon-s 0.5") + options);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  ASSERT_EQ(std::system(("cd '" IDENTUNE_SOURCE_DIR "' && '" IDENTUNE_EXE
                         "' fit datasets/paper-servo/data.csv --out '" +
                         (folder_ / "models.json").string() + "'" + options + " >/dev/null")
                            .c_str()),
            0);
  const std::string separate = Slurp(folder_ / "models.json");
  EXPECT_THAT(separate, HasSubstr(R"("initial": "rest")"));
  EXPECT_TRUE(separate == Slurp(folder_ / "out/models.json"));
}

TEST_F(Cli, RunRefusesAMissingFileAnExistingFolderAndUnidentifiableData) {
  Result r = Run("run missing.csv --out out");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("missing.csv"));
  EXPECT_FALSE(fs::exists(folder_ / "out"));

  fs::create_directories(folder_ / "existing");
  r = Run("run --out existing");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("existing: the output folder exists; give --force"));
  EXPECT_TRUE(fs::is_empty(folder_ / "existing"));

  std::string constant = "time,u,y\n";
  for (int k = 0; k < 200; ++k)
    constant += fmt::format("{},1,{}\n", k * 0.01, 0.5 + 0.001 * (k % 3));
  Write("constant.csv", constant);
  r = Run("run constant.csv --out out");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("constant.csv"));
  EXPECT_FALSE(fs::exists(folder_ / "out"));
}

TEST_F(Cli, ReportRebuildsTheReportFromTheFilesOfARun) {
  ASSERT_EQ(Run("run --out out --generations 20 --horizon-s 0.5").exit_code, 0);
  const Result r =
      Run("report --models out/models.json --gains out/gains.json --analysis out/analysis.json "
          "--out again.html");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string again = Slurp(folder_ / "again.html");
  EXPECT_GT(again.size(), 4000000u);  // the charting library is inlined
  const Result bad =
      Run("report --models out/gains.csv --gains out/gains.json --analysis "
          "out/analysis.json --out x.html");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_FALSE(fs::exists(folder_ / "x.html"));
}

}  // namespace

namespace {

constexpr const char* kTable1Dims =
    R"({"r1": 13.29, "r2": 60, "r3": 84.85, "r4": 60, "r5": 175, "r6": 50, "gamma_rad": 0, "pitch_mm": 10})";

TEST_F(Cli, MechanismAnalyzeSynthesizeAndTrackTheShippedTable1) {
  Write("dims.json", Slurp(IDENTUNE_SOURCE_DIR "/datasets/paper-table1/dims.json"));
  Result r = Run("mechanism analyze --dims dims.json --input-rpm 60 --points 36 --out profile.csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("drag link"));
  // Targets: the profile's speeds at 9 of its angles (rad/s -> rpm).
  std::istringstream lines(Slurp(folder_ / "profile.csv"));
  std::string line, targets = "q_rad,screw_rpm\n";
  std::getline(lines, line);
  EXPECT_EQ(line, "q_rad,r7_mm,phi_rad,dphi_dt_rad_per_s,d2phi_dt2_rad_per_s2");
  for (int i = 0; std::getline(lines, line); ++i) {
    if (i % 4 != 0) continue;
    std::vector<double> cells;
    std::istringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(std::stod(cell));
    targets += fmt::format("{},{}\n", cells[0], cells[3] * 60 / (2 * M_PI));
  }
  Write("targets.csv", targets);
  Write("bounds.json", R"({"r3": [80, 100]})");  // Table 1's r3 lies below Eq. 18's 85
  r = Run("mechanism synthesize --targets targets.csv --bounds bounds.json --out syn.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json syn = ParseFile(folder_ / "syn.json");
  // The targets are every 4th point of the profile, in round-trip text.
  EXPECT_NEAR(syn["r1"].get<double>(), 13.29, 1e-4);
  EXPECT_NEAR(syn["r3"].get<double>(), 84.85, 1e-4);
  // The other assembly branch is another motion.
  ASSERT_EQ(Run("mechanism analyze --dims dims.json --branch other --points 36 --out other.csv")
                .exit_code,
            0);
  EXPECT_NE(Slurp(folder_ / "other.csv"), Slurp(folder_ / "profile.csv"));
  Write("model.json", kPaperModel);
  Write("gains.json", R"({"Kp": 0.8568, "Ti": 0.0409, "Td": 0.01374, "b": 1, "N": 10})");
  r =
      Run("mechanism track --dims dims.json --model model.json --pid gains.json --input-rpm 60 "
          "--gear-ratio 10 --out track.csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto at = r.out.find("reduction by the controller: ");
  ASSERT_NE(at, std::string::npos) << r.out;
  EXPECT_GT(std::stod(r.out.substr(at + 29)), 0.0);  // the controller helps
  EXPECT_THAT(Slurp(folder_ / "track.csv"), StartsWith("time_s,motor_rpm_command,"));
}

TEST_F(Cli, MechanismRefusesInfeasibleDimensionsAndBadTargets) {
  Write("long.json", R"({"r1": 13.29, "r2": 60, "r3": 125, "r4": 60, "r5": 175, "r6": 50})");
  Result r = Run("mechanism analyze --dims long.json --out p.csv");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("long.json: the linkage cannot be assembled at the input angle"));
  EXPECT_FALSE(fs::exists(folder_ / "p.csv"));
  Write("typo.json", R"({"r1": 13.29, "r2": 60, "r3": 85, "r4": 60, "r5": 175, "r_6": 50})");
  r = Run("mechanism analyze --dims typo.json --out p.csv");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("r_6"));
  Write("outside.csv", "q_rad,screw_rpm\n0.1,100\n7.5,200\n");
  r = Run("mechanism synthesize --targets outside.csv --out d.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("outside.csv:3: q_rad 7.5 is outside one input revolution"));
  Write("few.csv", "q_rad,screw_rpm\n0.1,100\n0.5,200\n1,300\n");
  r = Run("mechanism synthesize --targets few.csv --out d.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("3 targets are fewer than the 6 unknowns"));
  EXPECT_FALSE(fs::exists(folder_ / "d.json"));
}

}  // namespace

namespace {

int RunAndInterrupt(const fs::path& folder, const std::vector<std::string>& arguments, int signal,
                    const fs::path& ready) {
  return identune::testing::RunAndInterrupt(IDENTUNE_EXE, folder, arguments, signal, ready);
}

TEST_F(Cli, InterruptedRunLeavesNoPartialFileAndSaysSo) {
  // Interrupted at once, and while it tunes (models.json written, 600 generations to go).
  const std::vector<std::string> run = {"run", "--out", "out", "--force", "--generations", "600"};
  for (const int signal : {SIGINT, SIGTERM}) {
    for (const char* ready : {"", "out/models.json"}) {
      fs::remove_all(folder_ / "out");
      const int code = RunAndInterrupt(folder_, run, signal, ready);
      EXPECT_EQ(code, 128 + signal) << "signal " << signal << " when '" << ready << "' exists";
      if (!fs::exists(folder_ / "out")) continue;
      for (const auto& entry : fs::directory_iterator(folder_ / "out")) {
        const std::string name = entry.path().filename().string();
        EXPECT_NE(name.front(), '.') << "temporary file left: " << name;
        if (entry.path().extension() == ".json") {
          EXPECT_NO_THROW(nlohmann::json::parse(Slurp(entry.path()))) << name << " is partial";
        }
      }
      if (*ready != '\0') {
        EXPECT_TRUE(fs::exists(folder_ / "out/models.json"));
        EXPECT_FALSE(fs::exists(folder_ / "out/report.html"));
      }
    }
  }
}

TEST_F(Cli, FullDiskIsAnErrorAndADeviceIsNeverReplaced) {
  Write("model.json", kPaperModel);
  const Result r = Run("simulate --model model.json --signal prbs --duration 1 --out /dev/full");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("/dev/full: cannot write: No space left on device"));
  EXPECT_TRUE(fs::is_character_file("/dev/full"));
  const Result folder = Run("simulate --model model.json --signal prbs --duration 1 --out .");
  EXPECT_EQ(folder.exit_code, 2);
  EXPECT_THAT(folder.err, HasSubstr("is a folder"));
}

TEST_F(Cli, RunIsByteIdenticalForOneAndTwoThreads) {
  ASSERT_EQ(Run("run --out one --threads 1 --generations 30 --horizon-s 0.5").exit_code, 0);
  ASSERT_EQ(Run("run --out two --threads 2 --generations 30 --horizon-s 0.5").exit_code, 0);
  for (const char* f :
       {"models.json", "gains.json", "analysis.json", "pid_gains.h", "pid_gains.json"}) {
    EXPECT_EQ(Slurp(folder_ / "one" / f), Slurp(folder_ / "two" / f)) << f;
  }
}

// A CSV (time,u,y at 10 ms) of the 23 levels -8.8 .. 8.8 V held 3 s each in a scrambled
// order (7 i mod 23), through a first-order lag (K 1.5, tau 0.3 s, exact ZOH recursion)
// behind a dead zone of half-width `zone` (0: none), or integrated (a position), with a
// deterministic uniform noise of +-0.05.
std::string DataFeatureCsv(double zone, bool integrate) {
  const double Ts = 0.01, a = std::exp(-Ts / 0.3);
  std::string csv = "time,u,y\n";
  double x = 0.0, position = 0.0;
  std::uint64_t state = 12345;
  for (int i = 0, k = 0; i < 23; ++i) {
    const double u = -8.8 + 0.8 * ((7 * i) % 23);
    const double v = u > zone ? u - zone : u < -zone ? u + zone : 0.0;
    for (int j = 0; j < 300; ++j, ++k) {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      const double noise = 0.1 * (static_cast<double>(state >> 11) * 0x1.0p-53 - 0.5);
      csv += fmt::format("{},{},{}\n", k * Ts, u, (integrate ? position : x) + noise);
      position += Ts * x;
      x = a * x + (1.0 - a) * 1.5 * v;
    }
  }
  return csv;
}

TEST_F(Cli, DataInfoWarnsOfADeadZoneOrAnIntegratingPlantAndOfNeitherForALinearLag) {
  struct Case {
    const char* file;
    double zone;
    bool integrate;
    const char* dead_zone;  // the expected warning's text, or nullptr for none
    const char* ramps;
  };
  for (const Case& c : {
           Case{"zone.csv", 2.0, false,
                "the output y does not move for |u| below about 2: a dead zone (static friction)?",
                nullptr},
           Case{"position.csv", 0.0, true, nullptr,
                "the output y ramps under constant input (22 of 23 holds): an integrating plant "
                "(a position signal?)"},
           Case{"lag.csv", 0.0, false, nullptr, nullptr},
       }) {
    Write(c.file, DataFeatureCsv(c.zone, c.integrate));
    const Result r = Run(std::string("data info ") + c.file);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    using Matcher = ::testing::Matcher<const std::string&>;
    EXPECT_THAT(r.out, c.dead_zone ? Matcher(HasSubstr(c.dead_zone)) : Not(HasSubstr("dead zone")))
        << c.file;
    EXPECT_THAT(
        r.out, c.ramps ? Matcher(HasSubstr(c.ramps)) : Not(HasSubstr("ramps under constant input")))
        << c.file;
  }
}

// Issue 15: a model with a dead zone. tune simulates it with the compensator and records
// the compensator in gains.json, analyze simulates the loop with both, export writes it
// into the header; tune and analyze say that Ms and the margins are of the linear part.
TEST_F(Cli, TuneAndAnalyzeADeadZoneModelSayMsIsOfTheLinearPart) {
  Write("dz.json", R"({"num": [2], "den": [0.5, 1], "delay_s": 0.05, "input": {"offset": 0, )"
                   R"("deadzone": {"lower": -2.0, "upper": 1.8}}})");
  const char* note =
      "Ms and margins are of the linear part, the dead-zone compensation taken as exact";
  const Result tuned = Run("tune --model dz.json --horizon-s 1 --generations 30 --out gains.json");
  ASSERT_EQ(tuned.exit_code, 0) << tuned.err;
  EXPECT_THAT(tuned.out, HasSubstr(note));
  EXPECT_THAT(tuned.out,
              HasSubstr("dead-zone compensator: u0 0, dead zone [-2, 1.8], band w 0.38"));
  const nlohmann::json gains = nlohmann::json::parse(Slurp(folder_ / "gains.json"));
  ASSERT_TRUE(gains.contains("compensator"));
  EXPECT_EQ(gains["compensator"]["lower"], -2.0);
  EXPECT_EQ(gains["compensator"]["upper"], 1.8);
  EXPECT_DOUBLE_EQ(gains["compensator"]["w"].get<double>(), 0.38);
  EXPECT_EQ(gains["model"]["input"]["deadzone"]["upper"], 1.8);
  const Result analysed = Run("analyze --model dz.json --pid gains.json");
  ASSERT_EQ(analysed.exit_code, 0) << analysed.err;
  EXPECT_THAT(analysed.out, HasSubstr(note));
  EXPECT_THAT(analysed.out, HasSubstr("dead zone [-2, 1.8]"));
  EXPECT_THAT(analysed.out, HasSubstr("compensator: u0 0, dead zone [-2, 1.8], band w 0.38"));
  ASSERT_EQ(Run("export gains.json --type double --out ctrl.h").exit_code, 0);
  EXPECT_THAT(Slurp(folder_ / "ctrl.h"), HasSubstr("umin, umax, u0, lower, upper, w;"));
}

TEST_F(Cli, TuneAFirstOrderModelWithoutDeadtimeExplainsItsDefaultBounds) {
  Write("fo.json", R"({"num": [2], "den": [1, 1]})");
  const Result r = Run("tune --model fo.json --horizon-s 0.5 --generations 30");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("bounds note: the model has no phase crossover"));
  EXPECT_THAT(r.out, HasSubstr("kp_max = 5 tau/(|K| 2 theta_e)"));
  EXPECT_THAT(r.out, HasSubstr("Kp (0, 2500)"));
  EXPECT_THAT(r.out, ::testing::Not(HasSubstr("linear part")));
}

}  // namespace
