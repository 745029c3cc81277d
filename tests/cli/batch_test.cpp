// identune batch end to end: a small generated fleet with one corrupt recording, run as a
// user would, against the single commands (fit, tune, export) on each recording.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/interrupt.h"
#include "support/shell.h"

namespace {

namespace fs = std::filesystem;
using identune::testing::CommandResult;
using identune::testing::Slurp;
using ::testing::HasSubstr;

// Kept cheap: two structures, a tiny GA on a short horizon (the suite also runs under the
// sanitizers).
constexpr const char* kBatchFit = "--structures P1D,P2D";
constexpr const char* kBatchTune = "--population 12 --generations 6 --horizon-s 0.4";

class Batch : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    folder_ = fs::path(::testing::TempDir()) / (std::string("identune_batch_") + info->name());
    fs::remove_all(folder_);
    fs::create_directories(folder_ / "fleet");
  }
  void TearDown() override { fs::remove_all(folder_); }

  CommandResult Run(const std::string& arguments) const {
    return identune::testing::RunIn(folder_, IDENTUNE_EXE, arguments);
  }

  void Write(const std::string& name, const std::string& content) const {
    std::ofstream(folder_ / name, std::ios::binary) << content;
  }
  std::string Read(const std::string& name) const { return Slurp(folder_ / name); }

  // fleet/rI.csv: the paper's plant with its gain varied by 2 % per recording, multi-level
  // steps (a different sequence per seed) at 1 ms with noise, 2.5 s (2501 samples).
  void Generate(int i, int seed) const {
    Write("plant.json",
          fmt::format(R"({{"num": [{}], "den": [1, 81.15, 1813], "delay_s": 0.0188}})",
                      1778.0 * (1.0 + 0.02 * i)));
    const CommandResult r = Run(fmt::format(
        "simulate --model plant.json --signal steps --Ts 0.001 --duration 2.5 --levels 0:5 "
        "--hold 0.2 --noise-sd 0.02 --seed {} --out fleet/r{}.csv --force",
        seed, i));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }

  // `count` recordings r0..r(count-1) and, with `corrupt`, a recording whose file name has a
  // comma and whose third row is not a number; the manifest lists them in that order, the
  // corrupt one third, with overrides on two rows.
  void Fleet(int count, bool corrupt) const {
    std::string manifest = "id,file,ms,max-delay-s\n";
    for (int i = 0; i < count; ++i) {
      Generate(i, i + 1);
      manifest +=
          fmt::format("r{},fleet/r{}.csv,{},{}\n", i, i, i == 1 ? "1.6" : "", i == 2 ? "0.1" : "");
      if (corrupt && i == 1) manifest += "bad,\"fleet/bad,1.csv\",,\n";
    }
    if (corrupt) Write("fleet/bad,1.csv", "time,u,y\n0,0,0\n0.001,1,x\n");
    Write("fleet.csv", manifest);
  }

  // The summary.jsonl rows of `out`, by id.
  std::map<std::string, nlohmann::json> Summary(const std::string& out) const {
    std::map<std::string, nlohmann::json> rows;
    std::istringstream lines(Read(out + "/summary.jsonl"));
    for (std::string line; std::getline(lines, line);) {
      const nlohmann::json row = nlohmann::json::parse(line);
      rows[row["id"].get<std::string>()] = row;
    }
    return rows;
  }

  // Modification times of every file under `out`, by path.
  std::map<std::string, fs::file_time_type> Times(const std::string& out) const {
    std::map<std::string, fs::file_time_type> times;
    for (const auto& entry : fs::recursive_directory_iterator(folder_ / out)) {
      if (entry.is_regular_file() && entry.path().parent_path() != folder_ / out) {
        times[fs::relative(entry.path(), folder_).string()] = entry.last_write_time();
      }
    }
    return times;
  }

  fs::path folder_;
};

// "N computed, M skipped" from batch's last stdout line.
std::pair<int, int> ComputedAndSkipped(const std::string& out) {
  int total = 0, computed = 0, skipped = 0;
  const auto at = out.rfind("batch: ");
  if (at == std::string::npos ||
      std::sscanf(out.c_str() + at, "batch: %d recordings, %d computed, %d skipped", &total,
                  &computed, &skipped) != 3) {
    return {-1, -1};
  }
  return {computed, skipped};
}

TEST_F(Batch, WritesWhatTheSingleCommandsWriteAndSummarisesEveryRecording) {
  Fleet(5, true);
  const std::string options = fmt::format("{} {}", kBatchFit, kBatchTune);
  const CommandResult r = Run(
      fmt::format("batch fleet.csv --out out --tune --export --prefix m1 --jobs 2 {}", options));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("batch: 1 of 6 recordings failed (see out/summary.csv)"));
  EXPECT_THAT(r.err, HasSubstr("batch: bad: fleet/bad,1.csv:3: column 'y': 'x' is not a number"));
  for (int i = 0; i < 5; ++i) {
    const std::string id = fmt::format("r{}", i), dir = "out/" + id;
    const std::string row = i == 1 ? " --ms 1.6" : i == 2 ? " --max-delay-s 0.1" : "";
    const std::string fit_row = i == 2 ? row : "", tune_row = i == 1 ? row : "";
    // The single commands, into files of their own beside the batch's.
    ASSERT_EQ(Run(fmt::format("fit fleet/{}.csv --out single.json {}{}", id, kBatchFit, fit_row))
                  .exit_code,
              0);
    EXPECT_EQ(Read("single.json"), Read(dir + "/models.json")) << id;
    ASSERT_EQ(Run(fmt::format("tune --model {}/models.json --out single.json --force {}{}", dir,
                              kBatchTune, tune_row))
                  .exit_code,
              0);
    EXPECT_EQ(Read("single.json"), Read(dir + "/gains.json")) << id;
    ASSERT_EQ(Run(fmt::format("export {}/gains.json --prefix m1 --out single.h", dir)).exit_code,
              0);
    EXPECT_EQ(Read("single.h"), Read(dir + "/pid_gains.h")) << id;
    ASSERT_EQ(Run(fmt::format(
                      "export {}/gains.json --prefix m1 --format json --out single.h --force", dir))
                  .exit_code,
              0);
    EXPECT_EQ(Read("single.h"), Read(dir + "/pid_gains.json")) << id;
    fs::remove(folder_ / "single.json");
    fs::remove(folder_ / "single.h");
  }
  EXPECT_FALSE(fs::exists(folder_ / "out/bad")) << "fit writes nothing for a corrupt file";

  const auto summary = Summary("out");
  ASSERT_EQ(summary.size(), 6u);
  for (int i = 0; i < 5; ++i) {
    const std::string id = fmt::format("r{}", i);
    const nlohmann::json& row = summary.at(id);
    const nlohmann::json models = nlohmann::json::parse(Read("out/" + id + "/models.json"));
    const nlohmann::json& selected = models["models"][models["selected_model"].get<int>()];
    const nlohmann::json gains = nlohmann::json::parse(Read("out/" + id + "/gains.json"));
    EXPECT_EQ(row["status"], "ok");
    EXPECT_EQ(row["exit_code"], 0);
    EXPECT_EQ(row["error"], "");
    EXPECT_EQ(row["file"], "fleet/" + id + ".csv");
    EXPECT_EQ(row["samples"], 2501);
    EXPECT_EQ(row["Ts_s"], 0.001);
    EXPECT_EQ(row["sha256"].get<std::string>().size(), 64u);
    EXPECT_EQ(row["selected_structure"], models["selected_structure"]);
    EXPECT_EQ(row["selected_order"], models["selected_order"]);
    EXPECT_EQ(row["validation_fit_percent"], selected["fit_percent"]["validation"]);
    for (const auto& [name, value] : selected["parameters"].items()) {
      EXPECT_EQ(row[name], value) << id << " " << name;
      EXPECT_EQ(row[name + "_sd"], selected["stddev"][name]) << id << " " << name;
    }
    EXPECT_TRUE(row["K"].is_null()) << "P2D has no K";
    for (const char* key : {"Kp", "Ti", "Td", "b", "N", "Ms"}) {
      EXPECT_EQ(row[key], gains[key]) << id << " " << key;
    }
    EXPECT_EQ(row["ise"], gains["objective"]["ise"]);
    // The tuner's new columns, as gains.json records them.
    EXPECT_EQ(row["objective"], "setpoint-ise");
    EXPECT_EQ(row["objective_value"], gains["objective"]["value"]);
    EXPECT_EQ(row["filter_order"], 0);
    EXPECT_TRUE(row["Tf"].is_null());
    EXPECT_EQ(row["Mt"], gains["Mt"]);
    EXPECT_EQ(row["Mks"], gains["Mks"]);
  }
  EXPECT_EQ(nlohmann::json::parse(Read("out/r1/gains.json"))["ms_limit"], 1.6) << "its own --ms";
  EXPECT_EQ(nlohmann::json::parse(Read("out/r0/gains.json"))["ms_limit"], 1.4);
  const nlohmann::json& bad = summary.at("bad");
  EXPECT_EQ(bad["status"], "failed");
  EXPECT_EQ(bad["exit_code"], 2);
  EXPECT_EQ(bad["error"], "fleet/bad,1.csv:3: column 'y': 'x' is not a number");
  EXPECT_TRUE(bad["selected_structure"].is_null());

  // The CSV: the header, and the rows in manifest order with the comma quoted (RFC 4180).
  std::istringstream csv(Read("out/summary.csv"));
  std::vector<std::string> lines;
  for (std::string line; std::getline(csv, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 7u);
  EXPECT_THAT(lines[0], ::testing::StartsWith(
                            "id,file,sha256,samples,Ts_s,status,exit_code,error,selected_structure,"
                            "selected_order,"));
  EXPECT_THAT(lines[0], ::testing::EndsWith(",warnings,Kp,Ti,Td,b,N,controller_Ts_s,ise,Ms,"
                                            "objective,objective_value,filter_order,Tf,Mt,Mks"));
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(std::count(lines[i + 1].begin(), lines[i + 1].end(), ','),
              std::count(lines[0].begin(), lines[0].end(), ',') + (i == 2 ? 2 : 0))
        << "row " << i << " (the failed one quotes two commas)";
  }
  EXPECT_THAT(lines[3], ::testing::StartsWith("bad,\"fleet/bad,1.csv\","));
  EXPECT_THAT(lines[3], HasSubstr(",failed,2,\"fleet/bad,1.csv:3: column 'y': 'x' is not a "
                                  "number\",,"));

  // One job gives the same bytes, the summary included.
  EXPECT_EQ(
      Run(fmt::format("batch fleet.csv --out one --tune --export --prefix m1 --jobs 1 {}", options))
          .exit_code,
      2);
  for (const auto& entry : fs::recursive_directory_iterator(folder_ / "out")) {
    if (!entry.is_regular_file()) continue;
    const fs::path relative = fs::relative(entry.path(), folder_ / "out");
    const std::string other = Read("one/" + relative.string());
    if (relative.filename() == "gains.json" || relative.filename() == ".batch.json") {
      // gains.json names its models.json by path (out/ID/ and one/ID/), .batch.json too.
      nlohmann::json a = nlohmann::json::parse(Slurp(entry.path())),
                     b = nlohmann::json::parse(other);
      if (relative.filename() == "gains.json") {
        a["model"].erase("file");
        b["model"].erase("file");
      }
      EXPECT_EQ(a, b) << relative;
    } else {
      EXPECT_EQ(Slurp(entry.path()), other) << relative;
    }
  }
}

TEST_F(Batch, RerunSkipsWhatIsUnchangedAndRedoesWhatChanged) {
  Fleet(4, true);
  const std::string batch = fmt::format("batch fleet.csv --out out {}", kBatchFit);
  CommandResult r = Run(batch);
  ASSERT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(ComputedAndSkipped(r.out), std::make_pair(5, 0));
  const std::string first_summary = Read("out/summary.csv");
  const auto first_rows = Summary("out");
  const auto before = Times("out");
  ASSERT_EQ(before.size(), 8u) << "models.json and .batch.json of four recordings";

  // Nothing changed: every good recording is skipped (the corrupt one is tried again), no
  // output is rewritten, and the summary reads the same.
  r = Run(batch);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(ComputedAndSkipped(r.out), std::make_pair(1, 4));
  EXPECT_EQ(Times("out"), before);
  EXPECT_EQ(Read("out/summary.csv"), first_summary);

  // One recording changes, one row's override changes, one folder is deleted: only those
  // three are redone.
  Generate(0, 99);
  std::string manifest = Read("fleet.csv");
  manifest.replace(manifest.find("r3,fleet/r3.csv,,"), 17, "r3,fleet/r3.csv,,0.05");
  Write("fleet.csv", manifest);
  fs::remove_all(folder_ / "out/r2");
  r = Run(batch);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(ComputedAndSkipped(r.out), std::make_pair(4, 1));
  const auto after = Times("out");
  for (const auto& [path, time] : after) {
    const bool redone =
        path.starts_with("out/r0/") || path.starts_with("out/r2/") || path.starts_with("out/r3/");
    if (!redone) {
      EXPECT_EQ(time, before.at(path)) << path;
    }
  }
  EXPECT_NE(after.at("out/r0/models.json"), before.at("out/r0/models.json"));
  EXPECT_NE(after.at("out/r3/models.json"), before.at("out/r3/models.json"));
  EXPECT_TRUE(fs::exists(folder_ / "out/r2/models.json"));
  const auto summary = Summary("out");
  EXPECT_NE(summary.at("r0")["sha256"], first_rows.at("r0")["sha256"]);
  EXPECT_EQ(summary.at("r1"), first_rows.at("r1"));
  ASSERT_EQ(
      Run(fmt::format("fit fleet/r3.csv --out r3.json {} --max-delay-s 0.05", kBatchFit)).exit_code,
      0);
  EXPECT_EQ(Read("r3.json"), Read("out/r3/models.json"));

  // --force redoes all.
  r = Run(batch + " --force");
  EXPECT_EQ(ComputedAndSkipped(r.out), std::make_pair(5, 0));
}

TEST_F(Batch, InterruptLeavesFinishedRecordingsWholeAndARerunCompletesTheRest) {
  // r0, then r1 as a named pipe that nothing writes, then r2 and r3. With one job the batch
  // finishes r0 (its record is written last) and then blocks opening r1, so the signal,
  // sent once r0's record exists, always finds it running: the interrupt contract of
  // atomic_file.h is then exit 130, the message, and no partial or temporary file.
  Generate(0, 1);
  Generate(2, 3);
  Generate(3, 4);
  ASSERT_EQ(::mkfifo((folder_ / "fleet/r1.csv").c_str(), 0600), 0) << std::strerror(errno);
  Write("fleet.csv",
        "id,file\nr0,fleet/r0.csv\nr1,fleet/r1.csv\nr2,fleet/r2.csv\nr3,fleet/r3.csv\n");
  const std::vector<std::string> batch = {"batch",  "fleet.csv", "--out",        "out",
                                          "--jobs", "1",         "--structures", "P1D,P2D"};
  const int code = identune::testing::RunAndInterrupt(IDENTUNE_EXE, folder_, batch, SIGINT,
                                                      "out/r0/.batch.json", "interrupt.err");
  EXPECT_EQ(code, 130);
  EXPECT_THAT(Read("interrupt.err"), HasSubstr("identune: interrupted; no partial file is left"));
  // r0 whole, nothing of the others, no temporary file, every JSON file complete; the
  // summary, if it was rewritten yet (at most once a second), lists r0 alone.
  std::vector<std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(folder_ / "out")) {
    if (!entry.is_regular_file()) continue;
    const std::string path = fs::relative(entry.path(), folder_).string();
    files.push_back(path);
    const std::string name = entry.path().filename().string();
    EXPECT_TRUE(name.front() != '.' || name == ".batch.json") << "temporary file left: " << path;
    if (entry.path().extension() == ".json") {
      EXPECT_NO_THROW(nlohmann::json::parse(Slurp(entry.path()))) << path << " is partial";
    }
  }
  std::sort(files.begin(), files.end());
  std::erase(files, "out/summary.csv");
  std::erase(files, "out/summary.jsonl");
  EXPECT_EQ(files, (std::vector<std::string>{"out/r0/.batch.json", "out/r0/models.json"}));
  if (fs::exists(folder_ / "out/summary.jsonl")) {
    const auto rows = Summary("out");
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(rows.begin()->first, "r0");
    EXPECT_EQ(rows.begin()->second["status"], "ok");
  }
  const std::string r0_models = Read("out/r0/models.json");

  // The pipe replaced by its recording: the rerun skips r0 and computes the three others.
  fs::remove(folder_ / "fleet/r1.csv");
  Generate(1, 2);
  std::string command;
  for (std::size_t i = 0; i < batch.size(); ++i) command += (i ? " " : "") + batch[i];
  const CommandResult r = Run(command);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(ComputedAndSkipped(r.out), std::make_pair(3, 1));
  EXPECT_EQ(Read("out/r0/models.json"), r0_models);
  const auto summary = Summary("out");
  ASSERT_EQ(summary.size(), 4u);
  for (const auto& [id, row] : summary) EXPECT_EQ(row["status"], "ok") << id;
}

TEST_F(Batch, TakesEveryRecordingOfAFolderSortedByName) {
  Generate(1, 2);
  Generate(0, 1);
  Write("fleet/notes.txt", "not a recording\n");
  const CommandResult r = Run(fmt::format("batch fleet --out out {}", kBatchFit));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string csv = Read("out/summary.csv");
  EXPECT_LT(csv.find("\nr0,fleet/r0.csv,"), csv.find("\nr1,fleet/r1.csv,"));
  ASSERT_EQ(Run(fmt::format("fit fleet/r1.csv --out r1.json {}", kBatchFit)).exit_code, 0);
  EXPECT_EQ(Read("r1.json"), Read("out/r1/models.json"));
  EXPECT_EQ(Summary("out").size(), 2u);
  EXPECT_FALSE(fs::exists(folder_ / "out/notes"));
}

TEST_F(Batch, AManifestCellSetsTheTunersNewOptionsAsTheirFlagsDo) {
  Generate(0, 1);
  Write("fleet.csv", "id,file,filter,objective,mks\na,fleet/r0.csv,2,load-iae,3\n");
  const CommandResult r =
      Run(fmt::format("batch fleet.csv --out out --tune {} {}", kBatchFit, kBatchTune));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const CommandResult single =
      Run(fmt::format("tune --model out/a/models.json --filter 2 --objective load-iae --mks 3 {} "
                      "--out single.json",
                      kBatchTune));
  ASSERT_EQ(single.exit_code, 0) << single.err;
  EXPECT_EQ(Read("single.json"), Read("out/a/gains.json"));
  const nlohmann::json gains = nlohmann::json::parse(Read("out/a/gains.json"));
  const nlohmann::json row = Summary("out").at("a");
  EXPECT_EQ(row["objective"], "load-iae");
  EXPECT_EQ(row["objective_value"], gains["objective"]["value"]);
  EXPECT_EQ(row["filter_order"], 2);
  EXPECT_EQ(row["Tf"], gains["Tf"]);
  EXPECT_EQ(row["Mks"], gains["Mks"]);
  EXPECT_LE(row["Mks"].get<double>(), 3.0);
}

TEST_F(Batch, RefusesABadManifestNamingItsLineAndColumn) {
  Write("fleet/a.csv", "time,u,y\n");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"id,file\na,fleet/a.csv\na,fleet/a.csv\n",
       "m.csv:3: column 'id': duplicate id 'a' (also on line 2)"},
      {"id,file\n,fleet/a.csv\n", "m.csv:2: column 'id': empty"},
      {"id,file\n../up,fleet/a.csv\n",
       "m.csv:2: column 'id': '../up' is not a safe folder name (1 to 100 letters, digits, '.', "
       "'_' or '-', not starting with '.')"},
      {"id,file\nsummary.csv,fleet/a.csv\n",
       "m.csv:2: column 'id': 'summary.csv' is the name of the batch's summary file"},
      {"id,file\na,\n", "m.csv:2: column 'file': empty"},
      {"id,file,colour\na,fleet/a.csv,red\n",
       "m.csv:1: unknown column 'colour' (the columns are "
       "id, file and batch's options without their dashes: "},
      {"id,ms\na,1.4\n", "m.csv:1: no column 'file' (the header must name id and file)"},
      {"id,file,ms\na,fleet/a.csv,0.5\n",
       "m.csv:2: column 'ms': --ms: must be in [1.0001, 100], got 0.5"},
      {"id,file,tf\na,fleet/a.csv,0.01\n",
       "m.csv:2: --tf: needs a measurement filter (--filter 1 or 2)"},
      {"id,file,N\na,fleet/a.csv,soon\n",
       "m.csv:2: column 'N': --N: 'soon' is neither a number nor 'tune'"},
      {"id,file,N,filter\na,fleet/a.csv,tune,2\n",
       "m.csv:2: --N: is tuned only without a measurement filter (--filter)"},
      {"id,file,structures\na,fleet/a.csv,P9D\n", "m.csv:2: column 'structures': --structures: "},
      {"id,file,max-delay-s\na,fleet/a.csv,soon\n",
       "m.csv:2: column 'max-delay-s': --max-delay-s: 'soon' is not a number"},
      {"id,file\na,fleet/a.csv,extra\n", "m.csv:2: 3 fields, the header has 2"},
      {"id,file\n\"a,fleet/a.csv\n",
       "m.csv:2: the quoted field starting at character 1 is not closed on its line"},
  };
  for (const auto& [manifest, message] : cases) {
    Write("m.csv", manifest);
    const CommandResult r = Run("batch m.csv --out out");
    EXPECT_EQ(r.exit_code, 2) << manifest;
    EXPECT_THAT(r.err, HasSubstr("identune: " + message)) << manifest;
    EXPECT_FALSE(fs::exists(folder_ / "out")) << "nothing is started: " << manifest;
  }
  EXPECT_EQ(Run("batch m.csv --out out --export").exit_code, 1) << "--export needs --tune";
}

}  // namespace
