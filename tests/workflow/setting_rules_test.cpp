// The settings' rules (workflow/setting_rules.h): one rule per field, read the same way by
// the CLI's flags and Python's keywords, and the Check functions of the steps.
#include "identune/workflow/setting_rules.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <string>

#include "identune/workflow/analyze.h"
#include "identune/workflow/export.h"
#include "identune/workflow/fit.h"
#include "identune/workflow/setting_error.h"
#include "identune/workflow/tune.h"

namespace identune::workflow {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(SettingRules, ReadAsTheirRangesWithTheBoundsIncludedOrNot) {
  EXPECT_EQ(RuleOf("Ts").Text(), "> 0");
  EXPECT_EQ(RuleOf("max_delay_s").Text(), ">= 0");
  EXPECT_EQ(RuleOf("ms_limit").Text(), "in [1.0001, 100]");
  EXPECT_EQ(RuleOf("umin").Text(), "finite");
  // The bounds: > 0 excludes 0, >= 0 and the closed ranges include their ends.
  EXPECT_FALSE(RuleOf("Ts").Accepts(0.0));
  EXPECT_TRUE(RuleOf("Ts").Accepts(1e-300));
  EXPECT_TRUE(RuleOf("max_delay_s").Accepts(0.0));
  EXPECT_TRUE(RuleOf("validation_fraction").Accepts(0.9));
  EXPECT_FALSE(RuleOf("validation_fraction").Accepts(0.9000000000000001));
  EXPECT_TRUE(RuleOf("population").Accepts(2));
  EXPECT_FALSE(RuleOf("population").Accepts(1));
  // Never a NaN or an infinity, whatever the range.
  for (const char* field : {"Ts", "max_delay_s", "ms_limit", "umin"}) {
    EXPECT_FALSE(RuleOf(field).Accepts(std::numeric_limits<double>::quiet_NaN())) << field;
    EXPECT_FALSE(RuleOf(field).Accepts(std::numeric_limits<double>::infinity())) << field;
  }
}

TEST(SettingRules, AViolationQuotesTheValueAsTheUserSpeltItOrInShortestForm) {
  EXPECT_EQ(Violation(RuleOf("max_delay_s"), -1.0), "must be >= 0, got -1");
  EXPECT_EQ(Violation(RuleOf("max_delay_s"), -1.0, "-1.0"), "must be >= 0, got -1.0");
  EXPECT_EQ(Violation(RuleOf("ms_limit"), 0.1 + 0.2),
            "must be in [1.0001, 100], got 0.30000000000000004");
  EXPECT_EQ(Violation(RuleOf("ms_limit"), 1.4), "");
}

TEST(SettingRules, RequireThrowsASettingErrorNamingTheField) {
  EXPECT_THAT([] { Require("population", 1); },
              ThrowsMessage<SettingError>("population: must be in [2, 100000], got 1"));
  try {
    Require("kp_max", std::optional<double>(-2.5));
    FAIL() << "kp_max = -2.5 passed";
  } catch (const SettingError& e) {
    EXPECT_EQ(e.field(), "kp_max");
    EXPECT_EQ(e.rule(), "must be > 0, got -2.5");
  }
  EXPECT_NO_THROW(Require("kp_max", std::optional<double>()));
  EXPECT_THROW(RuleOf("no_such_setting"), std::out_of_range);
}

TEST(SettingRules, LibraryFieldsAreNamedAsSettings) {
  EXPECT_EQ(InSettingTerms("give TuningOptions::kp_max, or CsvOptions::Ts and "
                           "ComparisonOptions::validation_fraction"),
            "give kp_max, or Ts and validation_fraction");
  EXPECT_EQ(InSettingTerms("no field here: Options::"), "no field here: ");
}

TEST(SettingChecks, TheDefaultsPassAndEachBrokenFieldIsNamed) {
  EXPECT_NO_THROW(CheckFitSettings(FitSettings{}));
  EXPECT_NO_THROW(CheckTuningSettings(TuningSettings{}));
  EXPECT_NO_THROW(CheckAnalyzeOptions(AnalyzeOptions{}));
  EXPECT_NO_THROW(CheckExportOptions(ExportOptions{}));

  FitSettings fit;
  fit.structures.structures = {"P2D", "P4D"};
  EXPECT_THAT(
      [&] { CheckFitSettings(fit); },
      ThrowsMessage<SettingError>(HasSubstr("structures: 'P4D' is not auto or a structure")));
  fit = {};
  fit.frf_segment = -8;
  EXPECT_THAT([&] { CheckFitSettings(fit); },
              ThrowsMessage<SettingError>("frf_segment: must be >= 0, got -8"));

  TuningSettings tune;
  tune.tuning.ga.selective_pressure = 2.5;
  EXPECT_THAT([&] { CheckTuningSettings(tune); },
              ThrowsMessage<SettingError>("selective_pressure: must be in [1, 2], got 2.5"));
  tune = {};
  tune.tuning.td_max = 0.0;
  EXPECT_THAT([&] { CheckTuningSettings(tune); },
              ThrowsMessage<SettingError>("td_max: must be > 0, got 0"));

  AnalyzeOptions analyze;
  analyze.noise_sd = -0.1;
  EXPECT_THAT([&] { CheckAnalyzeOptions(analyze); },
              ThrowsMessage<SettingError>("noise_sd: must be >= 0, got -0.1"));

  ExportOptions exported;
  exported.Tt = -1.0;
  EXPECT_THAT([&] { CheckExportOptions(exported); },
              ThrowsMessage<SettingError>("Tt: must be > 0, got -1"));
}

TEST(SettingChecks, TheRobustLossIsParsedIntoTheFitsOptionsOrRefusedByName) {
  FitSettings fit;
  fit.robust_loss = "huber:0.05";
  const ident::ComparisonOptions options = ComparisonOptionsOf(fit, false);
  EXPECT_EQ(options.fit.loss, ident::RobustLoss::kHuber);
  EXPECT_EQ(options.fit.loss_scale, 0.05);
  fit.robust_loss = "tukey:1";
  EXPECT_THAT([&] { (void)ComparisonOptionsOf(fit, false); },
              ThrowsMessage<SettingError>(
                  "robust_loss: 'tukey:1' is not none, huber:SCALE or cauchy:SCALE"));
  fit.robust_loss = "cauchy:-1";
  EXPECT_THAT([&] { (void)ComparisonOptionsOf(fit, false); },
              ThrowsMessage<SettingError>("robust_loss: scale '-1' is not a positive number"));
}

}  // namespace
}  // namespace identune::workflow
