// report.html opened by headless Chromium from a file:// URL with every network request
// sent to a dead proxy: no console error, nothing loaded from outside the page, a rendered
// chart of non-zero size in every section, and table numbers equal to the JSON files'.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "support/shell.h"

namespace {

namespace fs = std::filesystem;
using identune::testing::Shell;
using identune::testing::Slurp;
using nlohmann::json;
using ::testing::HasSubstr;

std::string Unescape(std::string s) {
  const std::pair<const char*, const char*> entities[] = {
      {"&quot;", "\""}, {"&#39;", "'"}, {"&lt;", "<"}, {"&gt;", ">"}, {"&amp;", "&"}};
  for (const auto& [from, to] : entities) {
    for (auto at = s.find(from); at != std::string::npos; at = s.find(from, at + 1))
      s.replace(at, std::string(from).size(), to);
  }
  return s;
}

// The value at a report key: "gains.Kp", "analysis.loop.Ms", "models[1].fit_percent.x".
const json* Resolve(const std::string& key, const json& models, const json& gains,
                    const json& analysis) {
  const json* node = nullptr;
  std::string rest;
  if (key.rfind("gains.", 0) == 0) {
    node = &gains;
    rest = key.substr(6);
  } else if (key.rfind("analysis.", 0) == 0) {
    node = &analysis;
    rest = key.substr(9);
  } else {
    node = &models;
    rest = key;
  }
  std::istringstream parts(rest);
  std::string part;
  while (std::getline(parts, part, '.')) {
    const auto bracket = part.find('[');
    const std::string name = part.substr(0, bracket);
    if (!node->is_object() || !node->contains(name)) return nullptr;
    node = &(*node)[name];
    if (bracket != std::string::npos) {
      const std::size_t index = std::stoul(part.substr(bracket + 1));
      if (!node->is_array() || index >= node->size()) return nullptr;
      node = &(*node)[index];
    }
  }
  return node;
}

// Renders `dir`/out/report.html in headless Chromium and checks it: no error, nothing
// loaded from outside, a rendered chart in every section, every table number equal to the
// files'; with `screenshot`, also a screenshot (IDENTUNE_SCREENSHOT). Returns the page's
// status (its charts, by id).
json RenderAndCheck(const fs::path& dir, int min_compared, bool screenshot) {
  const std::string url = "file://" + (dir / "out/report.html").string();
  const std::string browser = fmt::format(
      "'{}' --headless=new --no-sandbox --disable-gpu --no-first-run --disable-extensions "
      "--disable-background-networking --disable-component-update --disable-sync "
      "--proxy-server=http://127.0.0.1:9 --window-size=1280,5200 --virtual-time-budget=20000",
      IDENTUNE_CHROMIUM);
  EXPECT_EQ(Shell(fmt::format("cd '{}' && timeout 120 {} --dump-dom '{}' >dom.html 2>chrome.txt",
                              dir.string(), browser, url)),
            0)
      << Slurp(dir / "chrome.txt");
  const std::string dom = Slurp(dir / "dom.html");
  // Found without std::regex: its matcher recurses once per character, and the status text
  // (every chart's boxes and ranges) overflows the stack under AddressSanitizer.
  const std::string marker = "data-status=\"";
  const auto begin = dom.find(marker);
  const auto end = begin == std::string::npos ? begin : dom.find('"', begin + marker.size());
  if (end == std::string::npos) {
    ADD_FAILURE() << "the page's script did not finish";
    return json::object();
  }
  const json status = json::parse(Unescape(dom.substr(begin + marker.size(), end - begin - marker.size())));
  EXPECT_TRUE(status["errors"].empty()) << status["errors"].dump();
  EXPECT_TRUE(status["resources"].empty()) << status["resources"].dump();
  std::set<std::string> drawn;
  for (const auto& chart : status["charts"]) {
    if (chart["width"].get<double>() > 0 && chart["height"].get<double>() > 0 &&
        chart["traces"].get<int>() > 0) {
      drawn.insert(chart["section"].get<std::string>());
    }
  }
  for (const char* section :
       {"data", "models", "frequency", "controller", "robustness", "tracking"}) {
    EXPECT_TRUE(drawn.count(section)) << "no rendered chart in section " << section;
  }
  // Every number in a table equals the file's, exactly.
  const json models = json::parse(Slurp(dir / "out/models.json"));
  const json gains = json::parse(Slurp(dir / "out/gains.json"));
  const json analysis = json::parse(Slurp(dir / "out/analysis.json"));
  const std::regex cell("data-key=\"([^\"]+)\" data-value=\"([^\"]+)\"");
  int compared = 0;
  for (auto it = std::sregex_iterator(dom.begin(), dom.end(), cell); it != std::sregex_iterator();
       ++it) {
    const std::string key = (*it)[1].str();
    const json* value = Resolve(key, models, gains, analysis);
    EXPECT_NE(value, nullptr) << key;
    if (value == nullptr) continue;
    EXPECT_TRUE(value->is_number()) << key;
    if (!value->is_number()) continue;
    EXPECT_EQ(std::strtod((*it)[2].str().c_str(), nullptr), value->get<double>()) << key;
    ++compared;
  }
  EXPECT_GE(compared, min_compared);
  // No chart's title runs under its toolbar (Plotly's modebar, top right).
  for (const auto& chart : status["charts"]) {
    if (chart["title"].is_null() || chart["toolbar"].is_null()) continue;
    const json& t = chart["title"];
    const json& b = chart["toolbar"];
    const bool apart = t["right"].get<double>() <= b["left"].get<double>() ||
                       b["right"].get<double>() <= t["left"].get<double>() ||
                       t["bottom"].get<double>() <= b["top"].get<double>() ||
                       b["bottom"].get<double>() <= t["top"].get<double>();
    EXPECT_TRUE(apart) << chart["id"] << ": title " << t.dump() << " meets the toolbar "
                       << b.dump();
  }
  // The Nyquist view opens on -1, the 1/Ms circle about it and the unit circle, at equal
  // scales on both axes and large enough to read: the circle at least 120 px across.
  const double r = 1.0 / analysis["loop"]["Ms"].get<double>();
  for (const auto& chart : status["charts"]) {
    if (chart["id"] != "chart-nyquist") continue;
    const json& x = chart["axes"]["xaxis"];
    const json& y = chart["axes"]["yaxis"];
    EXPECT_TRUE(x.is_object() && y.is_object()) << chart.dump();
    if (!x.is_object() || !y.is_object()) continue;
    EXPECT_LE(x["range"][0].get<double>(), -1.0 - r);
    EXPECT_GE(x["range"][1].get<double>(), 1.0);
    EXPECT_LE(y["range"][0].get<double>(), -1.0);
    EXPECT_GE(y["range"][1].get<double>(), 1.0);
    // Not much more than that: the region that matters fills the view.
    EXPECT_LE(x["range"][1].get<double>() - x["range"][0].get<double>(), 2.0 * (1.0 + r) + 1.0);
    const double px = x["px_per_unit"].get<double>();
    EXPECT_NEAR(y["px_per_unit"].get<double>(), px, 0.01 * px);
    EXPECT_GE(2.0 * r * px, 120.0);
  }
  if (!screenshot) return status;
  EXPECT_EQ(Shell(fmt::format("cd '{}' && timeout 120 {} --screenshot='{}' '{}' >/dev/null 2>&1",
                              dir.string(), browser, IDENTUNE_SCREENSHOT, url)),
            0);
  EXPECT_TRUE(fs::exists(IDENTUNE_SCREENSHOT));
  return status;
}

json ChartById(const json& status, const std::string& id) {
  for (const auto& chart : status["charts"]) {
    if (chart["id"] == id) return chart;
  }
  return json::object();
}

// A fresh folder `name` with `identune run`'s files in out/: the paper's recording, tuned
// over a 1 s horizon with `generations` generations.
fs::path RunThePaperRecording(const std::string& name, int generations) {
  const fs::path dir = fs::path(::testing::TempDir()) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  EXPECT_EQ(Shell(fmt::format("cd '{}' && '{}' run --out out --generations {} --horizon-s 1 "
                              ">run.txt 2>&1",
                              dir.string(), IDENTUNE_EXE, generations)),
            0)
      << Slurp(dir / "run.txt");
  return dir;
}

TEST(Report, RendersOfflineInHeadlessChromiumAndAgreesWithTheFiles) {
  if (std::string(IDENTUNE_CHROMIUM).empty()) {
    GTEST_SKIP() << "chromium is not installed (scripts/test.sh installs it)";
  }
  const fs::path dir = RunThePaperRecording("identune_report_test", 40);
  ASSERT_FALSE(::testing::Test::HasFailure());
  const json status = RenderAndCheck(dir, 40, /*screenshot=*/true);
  // The paper's 10001 samples are plotted every third (at most 4000 points).
  ASSERT_EQ(json::parse(Slurp(dir / "out/models.json"))["recording"]["stride"], 3);
  EXPECT_THAT(status["summary"].get<std::string>(), HasSubstr("plotted every 3rd sample."));
  // No dead zone: no static characteristic.
  EXPECT_EQ(ChartById(status, "chart-static").value("traces", -1), 0);
  fs::remove_all(dir);
}

TEST(Report, ShowsTheStaticCharacteristicOfADeadZoneModel) {
  if (std::string(IDENTUNE_CHROMIUM).empty()) {
    GTEST_SKIP() << "chromium is not installed (scripts/test.sh installs it)";
  }
  const fs::path dir = fs::path(::testing::TempDir()) / "identune_report_deadzone_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  // A geared motor with a [-2, 2] V dead zone on a staircase over [-8.8, 8.8] V.
  std::ofstream(dir / "motor.json")
      << R"({"num": [333.333], "den": [1, 3.33333], "delay_s": 0.03,)"
      << R"( "input": {"deadzone": {"lower": -2.0, "upper": 2.0}}})";
  ASSERT_EQ(Shell(fmt::format("cd '{0}' && '{1}' simulate --model motor.json --signal steps "
                              "--Ts 0.01 --duration 120 --levels=-8.8:8.8 --hold 3 --noise-sd 5 "
                              "--seed 3 --out motor.csv >sim.txt 2>&1 && '{1}' run motor.csv "
                              "--out out --generations 20 --horizon-s 2 --N tune >run.txt 2>&1",
                              dir.string(), IDENTUNE_EXE)),
            0)
      << Slurp(dir / "sim.txt") << Slurp(dir / "run.txt");
  const json status = RenderAndCheck(dir, 20, /*screenshot=*/false);
  const json chart = ChartById(status, "chart-static");
  EXPECT_EQ(chart.value("traces", 0), 2) << status.dump();  // the model's line and the holds
  EXPECT_GT(chart.value("height", 0.0), 0.0);
  // --N tune: the card names N as tuned and carries gains.json's N (RenderAndCheck compared
  // the value).
  const std::string dom = Slurp(dir / "dom.html");
  EXPECT_THAT(dom, HasSubstr("N (tuned)"));
  EXPECT_THAT(dom, HasSubstr("data-key=\"gains.N\" data-value="));
  fs::remove_all(dir);
}

// The parts of the page that newer files bring: the load-disturbance response beside the
// set-point one, Mks beside Mt, every objective's value for the controller and each
// baseline, and the trade-off front with the chosen controller. gains.json's keys are
// written here (as `tune` writes them), so that the test does not depend on a tuning.
TEST(Report, DrawsTheLoadResponseTheObjectivesAndTheTradeoffFront) {
  if (std::string(IDENTUNE_CHROMIUM).empty()) {
    GTEST_SKIP() << "chromium is not installed (scripts/test.sh installs it)";
  }
  const fs::path dir = RunThePaperRecording("identune_report_parts_test", 10);
  ASSERT_FALSE(::testing::Test::HasFailure());
  json gains = json::parse(Slurp(dir / "out/gains.json"));
  const auto values = [](double scale) {
    return json{{"setpoint_ise", 0.0125 * scale},
                {"setpoint_iae", 0.0375 * scale},
                {"load_iae", 0.3375 * scale},
                {"load_ise", 0.0625 * scale},
                {"load_ie", 0.3379 * scale}};
  };
  gains["objective"]["name"] = "load-iae";
  gains["objective"]["value"] = 0.3375;
  gains["filter_order"] = 2;  // the controller card shows Tf in place of N
  gains["Tf"] = 0.0021;
  gains["objective"]["values"] = values(1.0);
  int baselines = 0;
  for (auto& [name, b] : gains["baselines"].items()) {
    if (!b.contains("Kp") || b["Kp"].is_null()) continue;
    b["values"] = values(1.5 + baselines);
    b["objective_value"] = b["values"]["load_iae"];
    ++baselines;
  }
  ASSERT_GT(baselines, 0) << gains["baselines"].dump();
  json points = json::array();
  const double limits[] = {2.5, 5.0, 10.0, 20.0, 40.0};
  for (int i = 0; i < 5; ++i) {
    json p = {{"limit", limits[i]}, {"feasible", i > 0}};
    for (const char* key : {"objective", "Ms", "Mt", "Mks", "Kp", "Ti", "Td", "b", "Tf"}) {
      p[key] = nullptr;
    }
    p["filter_order"] = nullptr;
    if (i > 0) {
      p.update({{"objective", 0.9 / i},
                {"Ms", 1.2 + 0.1 * i},
                {"Mt", 1.0 + 0.05 * i},
                {"Mks", 0.9 * limits[i]},
                {"Kp", 0.5 * i},
                {"Ti", 0.6 - 0.05 * i},
                {"Td", 0.01 * i},
                {"b", 1.25},
                {"filter_order", 2},
                {"Tf", 0.002 / i}});
    }
    points.push_back(p);
  }
  gains["tradeoff"] = {{"limit", "mks"},
                       {"points", points},
                       {"chosen", {{"limit", 10.0}, {"value", 8.75}, {"objective", 0.45}}}};
  std::ofstream(dir / "out/gains.json") << gains.dump(1);
  ASSERT_EQ(Shell(fmt::format("cd '{}/out' && '{}' report --models models.json --gains gains.json "
                              "--analysis analysis.json --run run.json --out report.html "
                              "--force >report.txt 2>&1",
                              dir.string(), IDENTUNE_EXE)),
            0)
      << Slurp(dir / "out/report.txt");
  const json analysis = json::parse(Slurp(dir / "out/analysis.json"));
  ASSERT_TRUE(analysis["load_response"].is_object());
  ASSERT_TRUE(analysis["loop"]["Mks"].is_number());
  const json status = RenderAndCheck(dir, 60, /*screenshot=*/false);
  // Every new number is in a table, with its key (RenderAndCheck compared their values).
  const std::string dom = Slurp(dir / "dom.html");
  for (const char* key : {"analysis.loop.Mks", "analysis.load_response.iae",
                          "analysis.load_response.ie", "analysis.load_response.peak_abs_y",
                          "gains.objective.value", "gains.objective.values.load_ie", "gains.Tf",
                          "gains.tradeoff.points[4].Tf", "gains.tradeoff.points[1].Mks"}) {
    EXPECT_THAT(dom, HasSubstr(fmt::format("data-key=\"{}\" data-value=", key))) << key;
  }
  EXPECT_THAT(dom, HasSubstr("load IAE (tuned for)"));
  EXPECT_THAT(dom, HasSubstr("Tf [s] (filter of order 2)"));
  EXPECT_THAT(dom, Not(HasSubstr("data-key=\"gains.N\"")));
  EXPECT_THAT(dom,
              ::testing::ContainsRegex("load-iae over [0-9.]+ s \\(unit load step at the plant "
                                       "input\\)"));
  // The load response is drawn beside the set-point response: y and u.
  const json load = ChartById(status, "chart-load");
  EXPECT_EQ(load.value("traces", 0), 2) << status.dump();
  EXPECT_GT(load.value("height", 0.0), 0.0);
  EXPECT_EQ(load.value("section", ""), "tracking");
  // The front: objective against the limit over the feasible points, and the chosen
  // controller at (its Mks, its objective).
  const json front = ChartById(status, "chart-tradeoff");
  ASSERT_TRUE(front.contains("data")) << status.dump();
  ASSERT_EQ(front["data"].size(), 2u);
  std::vector<double> x, y;
  for (const json& p : points) {
    if (!p["feasible"].get<bool>()) continue;
    x.push_back(p["limit"].get<double>());
    y.push_back(p["objective"].get<double>());
  }
  EXPECT_EQ(front["data"][0]["x"].get<std::vector<double>>(), x);
  EXPECT_EQ(front["data"][0]["y"].get<std::vector<double>>(), y);
  EXPECT_EQ(front["data"][1]["x"], json::array({8.75}));
  EXPECT_EQ(front["data"][1]["y"], json::array({0.45}));
  EXPECT_GT(front.value("height", 0.0), 0.0);
  EXPECT_EQ(front["axis_titles"], json::array({"Mks limit", "load-iae"}));
  fs::remove_all(dir);
}

}  // namespace
