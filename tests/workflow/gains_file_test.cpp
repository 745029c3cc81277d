// gains.json round trips (workflow/gains_json.h writes, gains_file.h reads): a tuned
// controller with a measurement filter reads back as the same PidGains, bit for bit, and the
// reader refuses a filter it cannot build, naming the file and the key.
#include "identune/workflow/gains_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <string>

#include "identune/analysis/error.h"
#include "identune/design/refined_pid.h"
#include "identune/design/tuning_objective.h"
#include "identune/workflow/export.h"
#include "identune/workflow/gains_json.h"
#include "identune/workflow/tune.h"

namespace identune::workflow {
namespace {

using ::testing::ThrowsMessage;

// The paper's plant, tuned with small GA settings (a feasible tuning is all these tests need).
TuneStep TunePaper(const TuningSettings& settings) {
  const analysis::TransferFunction g({1778.0}, {1.0, 81.15, 1813.0}, 0.0188);
  const PlantSet plants{
      {ModelEntry{g.order(), g, {}}}, g, std::nullopt, std::nullopt, "model.json", {}};
  return Tune(plants, ResolveTuning(settings, std::nullopt), settings);
}

TuningSettings Small() {
  TuningSettings s;
  s.tuning.ga.population = 30;
  s.tuning.ga.generations = 30;
  s.tuning.closed_loop.horizon_s = 0.5;
  return s;
}

void ExpectSameGains(const design::PidGains& a, const design::PidGains& b) {
  EXPECT_EQ(a.Kp(), b.Kp());
  EXPECT_EQ(a.Ti(), b.Ti());
  EXPECT_EQ(a.Td(), b.Td());
  EXPECT_EQ(a.b(), b.b());
  EXPECT_EQ(a.N(), b.N());
  EXPECT_EQ(a.Tt(), b.Tt());
  EXPECT_EQ(a.umin(), b.umin());
  EXPECT_EQ(a.umax(), b.umax());
  EXPECT_EQ(a.filter().order, b.filter().order);
  EXPECT_EQ(a.filter().Tf, b.filter().Tf);
}

TEST(GainsFile, ATunedFilterReadsBackBitForBitAndReachesTheExport) {
  TuningSettings s = Small();
  s.tuning.filter_order = 2;
  const TuneStep step = TunePaper(s);
  ASSERT_TRUE(step.result.IsSolutionUsable()) << step.result.message;
  const design::PidGains& tuned = *step.result.gains;
  ASSERT_EQ(tuned.filter().order, 2);
  // Tuned within (Ts, tf_max): not the bound of an untuned default.
  EXPECT_GT(tuned.filter().Tf, step.result.bounds.tf_min);
  EXPECT_LT(tuned.filter().Tf, step.result.bounds.tf_max);

  const std::string text = FormatGainsFile(step);
  const nlohmann::json file = nlohmann::json::parse(text);
  EXPECT_EQ(file["filter_order"], 2);
  EXPECT_EQ(file["bounds"]["Tf"][0].get<double>(), step.result.bounds.tf_min);
  ExpectSameGains(ParseGains(text, "gains.json"), tuned);
  // The document `run` and `batch` hand to the export in memory, and the export's gains.
  const GainsDocument document = GainsDocumentOf(step, "gains.json");
  ExpectSameGains(document.gains, tuned);
  const ExportStep exported = Export(document, ExportOptions{});
  ExpectSameGains(exported.gains, tuned);
  const design::PidCoefficients c = design::Discretize(tuned, step.tuning.closed_loop.Ts);
  EXPECT_EQ(exported.coefficients.filter_order, 2);
  EXPECT_EQ(exported.coefficients.f0, c.f0);
  EXPECT_EQ(exported.coefficients.f1, c.f1);
  EXPECT_EQ(exported.coefficients.f2, c.f2);
}

// A tuned N (--N tune): its N, exp of its gene, reads back bit for bit and reaches the
// export's derivative coefficients; the file says it was tuned and within which range.
TEST(GainsFile, ATunedNReadsBackBitForBitAndReachesTheExport) {
  TuningSettings s = Small();
  s.tuning.tune_N = true;
  const TuneStep step = TunePaper(s);
  ASSERT_TRUE(step.result.IsSolutionUsable()) << step.result.message;
  const design::PidGains& tuned = *step.result.gains;
  EXPECT_NE(tuned.N(), s.tuning.N) << "N was not tuned";
  EXPECT_GE(tuned.N(), 2.0);
  EXPECT_LE(tuned.N(), 100.0);
  const std::string text = FormatGainsFile(step);
  const nlohmann::json file = nlohmann::json::parse(text);
  EXPECT_EQ(file["N_tuned"], true);
  EXPECT_EQ(file["N"].get<double>(), tuned.N());
  EXPECT_EQ(file["bounds"]["N"], nlohmann::json::parse("[2.0, 100.0]"));
  EXPECT_FALSE(file["bounds"].contains("Tf"));
  ExpectSameGains(ParseGains(text, "gains.json"), tuned);
  const ExportStep exported = Export(GainsDocumentOf(step, "gains.json"), ExportOptions{});
  const design::PidCoefficients c = design::Discretize(tuned, step.tuning.closed_loop.Ts);
  EXPECT_EQ(exported.coefficients.ad, c.ad);
  EXPECT_EQ(exported.coefficients.bd, c.bd);
}

TEST(GainsFile, TheDefaultTuningGainsOnlyTheNewKeys) {
  const TuneStep step = TunePaper(Small());
  ASSERT_TRUE(step.result.IsSolutionUsable()) << step.result.message;
  const nlohmann::json file = nlohmann::json::parse(FormatGainsFile(step));
  EXPECT_EQ(file["filter_order"], 0);
  EXPECT_TRUE(file["Tf"].is_null());
  EXPECT_TRUE(file["mt_limit"].is_null());
  EXPECT_TRUE(file["mks_limit"].is_null());
  EXPECT_FALSE(file.contains("tradeoff"));
  EXPECT_FALSE(file["bounds"].contains("Tf"));
  EXPECT_FALSE(file["bounds"].contains("N"));
  EXPECT_EQ(file["N_tuned"], false);
  EXPECT_EQ(file["N"], 10.0);
  const nlohmann::json& objective = file["objective"];
  EXPECT_EQ(objective["name"], "setpoint-ise");
  // The paper's objective: "ise" is the tuning's own value, as it has always been.
  EXPECT_EQ(objective["ise"].get<double>(), step.result.objective);
  EXPECT_EQ(objective["value"].get<double>(), step.result.objective);
  EXPECT_EQ(objective["values"]["setpoint_ise"].get<double>(),
            step.result.per_model.front().values.setpoint_ise);
  // load-ie is Ti/Kp (tuning_objective.h).
  EXPECT_DOUBLE_EQ(objective["values"]["load_ie"].get<double>(),
                   step.result.gains->Ti() / step.result.gains->Kp());
  ExpectSameGains(ParseGains(FormatGainsFile(step), "gains.json"), *step.result.gains);
}

TEST(GainsFile, AnotherObjectiveKeepsTheSetPointIseUnderIse) {
  TuningSettings s = Small();
  s.tuning.objective = design::TuningObjective::kLoadIae;
  const TuneStep step = TunePaper(s);
  ASSERT_TRUE(step.result.IsSolutionUsable()) << step.result.message;
  const nlohmann::json file = nlohmann::json::parse(FormatGainsFile(step));
  const design::ObjectiveValues v =
      design::EvaluateObjectives(step.models.front(), *step.result.gains, step.tuning.closed_loop);
  EXPECT_EQ(file["objective"]["name"], "load-iae");
  EXPECT_EQ(file["objective"]["ise"].get<double>(), v.setpoint_ise);
  EXPECT_EQ(file["objective"]["values"]["load_iae"].get<double>(), v.load_iae);
  EXPECT_NEAR(file["objective"]["value"].get<double>(), v.load_iae, 1e-12 * v.load_iae);
  EXPECT_EQ(file["b"], 1.0) << "a load objective does not tune b";
  for (const auto& [key, baseline] : file["baselines"].items()) {
    if (!baseline.contains("values")) continue;
    EXPECT_EQ(baseline["objective_value"], baseline["values"]["load_iae"]) << key;
  }
}

TEST(GainsFile, AnOldFileWithoutTheKeysHasNoFilter) {
  const design::PidGains g = ParseGains(
      R"({"Kp": 1.5396, "Ti": 0.5203, "Td": 0.01808, "b": 1.6685, "N": 10})", "old.json");
  EXPECT_EQ(g.filter().order, 0);
  EXPECT_EQ(g.Kp(), 1.5396);
  const design::PidGains none =
      ParseGains(R"({"Kp": 1, "Ti": 1, "Td": 0, "filter_order": 0, "Tf": null})", "none.json");
  EXPECT_EQ(none.filter().order, 0);
  const design::PidGains first =
      ParseGains(R"({"Kp": 1, "Ti": 1, "Td": 0.1, "filter_order": 1, "Tf": 0.01})", "one.json");
  EXPECT_EQ(first.filter().order, 1);
  EXPECT_EQ(first.filter().Tf, 0.01);
}

TEST(GainsFile, RefusesAFilterItCannotBuildNamingTheFileAndKey) {
  const auto refuses = [](const std::string& keys, const std::string& message) {
    EXPECT_THAT([&] { ParseGains(R"({"Kp": 1, "Ti": 1, "Td": 0.1, )" + keys + "}", "g.json"); },
                ThrowsMessage<InvalidInput>(message))
        << keys;
  };
  refuses(R"("filter_order": 3, "Tf": 0.01)",
          "g.json: key 'filter_order': 3 is not a whole number from 0 to 2");
  refuses(R"("filter_order": 1.5, "Tf": 0.01)",
          "g.json: key 'filter_order': 1.5 is not a whole number from 0 to 2");
  refuses(R"("filter_order": 2)", "g.json: key 'Tf': filter_order 2 needs its time constant [s]");
  refuses(R"("filter_order": 2, "Tf": null)",
          "g.json: key 'Tf': filter_order 2 needs its time constant [s]");
  refuses(R"("filter_order": 2, "Tf": 0)", "g.json: key 'Tf': 0 s is not positive");
  refuses(R"("filter_order": 1, "Tf": "fast")", "g.json: key 'Tf': \"fast\" is not a number");
  refuses(R"("Tf": 0.01)",
          "g.json: key 'Tf': a measurement filter's time constant needs 'filter_order' 1 or 2");
}

}  // namespace
}  // namespace identune::workflow
