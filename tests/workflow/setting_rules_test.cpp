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
#include "identune/workflow/flag_names.h"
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

TEST(SettingChecks, TheTunersNewLimitsFilterAndTradeoffHaveTheirRules) {
  const auto refuses = [](const TuningSettings& s, const std::string& message) {
    EXPECT_THAT([&] { CheckTuningSettings(s); }, ThrowsMessage<SettingError>(message));
  };
  TuningSettings tune;
  tune.tuning.mt_limit = 0.5;
  refuses(tune, "mt_limit: must be >= 1, got 0.5");
  tune = {};
  tune.tuning.mks_limit = 0.0;
  refuses(tune, "mks_limit: must be > 0, got 0");
  tune = {};
  tune.tuning.filter_order = 3;
  refuses(tune, "filter_order: must be in [0, 2], got 3");
  tune = {};
  tune.tuning.filter_order = 1;
  tune.tuning.Tf = -0.01;
  refuses(tune, "Tf: must be > 0, got -0.01");
  tune = {};
  tune.tradeoff_points = 1;
  refuses(tune, "tradeoff_points: must be in [2, 1000], got 1");
  tune = {};
  tune.tuning.mt_limit = 1.0;  // Mt >= |T(0)| = 1: the limit 1 itself is allowed
  tune.tuning.filter_order = 2;
  tune.tuning.tf_max = 0.05;
  EXPECT_NO_THROW(CheckTuningSettings(tune));
}

TEST(SettingChecks, AFilterTimeConstantWithoutAFilterIsRefusedNamingBoth) {
  TuningSettings tune;
  tune.tuning.Tf = 0.01;
  try {
    CheckTuningSettings(tune);
    FAIL() << "Tf without a filter passed";
  } catch (const SettingError& e) {
    EXPECT_EQ(e.field(), "Tf");
    // Python names the keywords, the CLI the flags.
    EXPECT_EQ(InSettingTerms(e.what()), "Tf: needs a measurement filter (filter_order 1 or 2)");
    EXPECT_EQ(FlagOf(e.field()) + ": " + InFlagTerms(e.rule()),
              "--tf: needs a measurement filter (--filter 1 or 2)");
  }
  tune = {};
  tune.tuning.tf_max = 0.01;
  EXPECT_THAT([&] { CheckTuningCombination(tune); },
              ThrowsMessage<SettingError>(HasSubstr("tf_max: needs a measurement filter")));
  tune.tuning.filter_order = 1;
  tune.tuning.Tf = 0.002;
  EXPECT_THAT([&] { CheckTuningCombination(tune); },
              ThrowsMessage<SettingError>(HasSubstr("tf_max: bounds a tuned Tf")));
  tune.tuning.tf_max.reset();
  EXPECT_NO_THROW(CheckTuningCombination(tune));
}

// A tuned N: its range is fixed, so tf_max (a tuned filter's) is refused beside it; beside a
// measurement filter N does not act, so a tuned one is refused, in the flags' terms too.
TEST(SettingChecks, ATunedNRefusesTfMaxAndAFilter) {
  TuningSettings tune;
  tune.tuning.tune_N = true;
  EXPECT_NO_THROW(CheckTuningSettings(tune));
  tune.tuning.tf_max = 0.01;
  try {
    CheckTuningCombination(tune);
    FAIL() << "tf_max beside a tuned N passed";
  } catch (const SettingError& e) {
    EXPECT_EQ(FlagOf(e.field()) + ": " + InFlagTerms(e.rule()),
              "--tf-max: needs a measurement filter (--filter 1 or 2)");
  }
  tune.tuning.filter_order = 2;
  tune.tuning.tf_max.reset();
  try {
    CheckTuningCombination(tune);
    FAIL() << "a tuned N beside a filter passed";
  } catch (const SettingError& e) {
    EXPECT_EQ(e.field(), "N");
    EXPECT_EQ(FlagOf(e.field()) + ": " + InFlagTerms(e.rule()),
              "--N: is tuned only without a measurement filter (--filter): with one N does not "
              "act");
  }
}

TEST(SettingChecks, TheNewFieldsAreNamedByTheirFlags) {
  EXPECT_EQ(FlagOf("mt_limit"), "--mt");
  EXPECT_EQ(FlagOf("mks_limit"), "--mks");
  EXPECT_EQ(FlagOf("filter_order"), "--filter");
  EXPECT_EQ(FlagOf("Tf"), "--tf");
  EXPECT_EQ(FlagOf("tf_max"), "--tf-max");
  EXPECT_EQ(FlagOf("tradeoff_points"), "--tradeoff-points");
  EXPECT_EQ(InFlagTerms("relax TuningOptions::mks_limit, TuningOptions::mt_limit or widen "
                        "TuningOptions::tf_max (or fix TuningOptions::Tf)"),
            "relax --mks, --mt or widen --tf-max (or fix --tf)");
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
