// A batch recording's settings by name (workflow/recording_settings.h): each name sets its
// own field, by its flag's rule and words.
#include "identune/workflow/recording_settings.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <vector>

#include "identune/analysis/error.h"
#include "identune/workflow/batch_recording.h"

namespace identune::workflow {
namespace {

std::string Set(RecordingOptions& o, const char* name, const std::string& text) {
  const RecordingSetting* s = FindRecordingSetting(name);
  EXPECT_NE(s, nullptr) << name;
  return s == nullptr ? "no such setting" : s->set(o, text);
}

TEST(RecordingSettings, EachNameSetsItsOwnField) {
  RecordingOptions o;
  EXPECT_EQ(Set(o, "ms", "1.3"), "");
  EXPECT_EQ(o.tuning.tuning.ms_limit, 1.3);
  EXPECT_EQ(Set(o, "population", "40"), "");
  EXPECT_EQ(o.tuning.tuning.ga.population, 40);
  EXPECT_EQ(Set(o, "generations", "7"), "");
  EXPECT_EQ(o.tuning.tuning.ga.generations, 7);
  EXPECT_EQ(Set(o, "kp-max", "2.5"), "");
  EXPECT_EQ(o.tuning.tuning.kp_max, 2.5);
  EXPECT_EQ(Set(o, "td-max", "0.25"), "");
  EXPECT_EQ(o.tuning.tuning.td_max, 0.25);
  EXPECT_FALSE(o.tuning.tuning.ti_max.has_value());
  EXPECT_FALSE(o.tuning.Ts_given);
  EXPECT_EQ(Set(o, "Ts", "0.002"), "");
  EXPECT_EQ(o.tuning.tuning.closed_loop.Ts, 0.002);
  EXPECT_TRUE(o.tuning.Ts_given);
  EXPECT_EQ(Set(o, "data-Ts", "0.01"), "");
  EXPECT_EQ(o.fit.columns.Ts, 0.01);
  EXPECT_EQ(Set(o, "max-delay-s", "0.2"), "");
  EXPECT_EQ(o.fit.max_delay_s, 0.2);
  EXPECT_EQ(Set(o, "structures", "P1D,P2DZ"), "");
  EXPECT_EQ(o.fit.structures.structures, (std::vector<std::string>{"P1D", "P2DZ"}));
  EXPECT_EQ(Set(o, "orders", "3,1"), "");
  EXPECT_EQ(o.fit.structures.orders, (std::vector<int>{3, 1}));
  EXPECT_EQ(Set(o, "deadzone", "asymmetric"), "");
  EXPECT_EQ(o.fit.structures.deadzone, DeadZoneChoice::kAsymmetric);
  EXPECT_EQ(Set(o, "ms-loop", "sampled"), "");
  EXPECT_EQ(o.tuning.tuning.ms_loop, design::LoopScreen::Loop::kSampled);
  EXPECT_EQ(Set(o, "robust", "true"), "");
  EXPECT_TRUE(o.tuning.robust);
  EXPECT_EQ(Set(o, "no-polish", "1"), "");
  EXPECT_TRUE(o.tuning.no_polish);
  EXPECT_EQ(Set(o, "type", "double"), "");
  EXPECT_EQ(o.exported.real_type, design::RealType::kDouble);
  EXPECT_EQ(Set(o, "umax", "12"), "");
  EXPECT_EQ(o.exported.umax, 12.0);
  EXPECT_EQ(Set(o, "input", "volts"), "");
  EXPECT_EQ(o.fit.columns.input_column, "volts");
}

TEST(RecordingSettings, TheTunersNewOptionsAreCellsToo) {
  RecordingOptions o;
  EXPECT_EQ(Set(o, "objective", "load-iae"), "");
  EXPECT_EQ(o.tuning.tuning.objective, design::TuningObjective::kLoadIae);
  EXPECT_EQ(Set(o, "filter", "2"), "");
  EXPECT_EQ(o.tuning.tuning.filter_order, 2);
  EXPECT_EQ(Set(o, "filter", "none"), "");
  EXPECT_EQ(o.tuning.tuning.filter_order, 0);
  EXPECT_EQ(Set(o, "tf", "0.004"), "");
  EXPECT_EQ(o.tuning.tuning.Tf, 0.004);
  EXPECT_EQ(Set(o, "tf-max", "0.02"), "");
  EXPECT_EQ(o.tuning.tuning.tf_max, 0.02);
  EXPECT_EQ(Set(o, "mt", "1.3"), "");
  EXPECT_EQ(o.tuning.tuning.mt_limit, 1.3);
  EXPECT_EQ(Set(o, "mks", "8"), "");
  EXPECT_EQ(o.tuning.tuning.mks_limit, 8.0);
  EXPECT_EQ(Set(o, "tradeoff", "mks"), "");
  EXPECT_EQ(o.tuning.tradeoff, TradeoffChoice::kMks);
  EXPECT_EQ(Set(o, "tradeoff-points", "4"), "");
  EXPECT_EQ(o.tuning.tradeoff_points, 4);
  // N: a number (fixed) or "tune"; a number after "tune" fixes it again.
  EXPECT_EQ(Set(o, "N", "tune"), "");
  EXPECT_TRUE(o.tuning.tuning.tune_N);
  EXPECT_EQ(Set(o, "N", "12"), "");
  EXPECT_FALSE(o.tuning.tuning.tune_N);
  EXPECT_EQ(o.tuning.tuning.N, 12.0);
  EXPECT_EQ(Set(o, "N", "auto"), "'auto' is neither a number nor 'tune'");
  EXPECT_EQ(Set(o, "N", "-1"), "must be > 0, got -1");
  EXPECT_EQ(o.tuning.tuning.N, 12.0);
  EXPECT_EQ(Set(o, "filter", "3"), "'3' is not one of none, 1, 2");
  EXPECT_EQ(Set(o, "objective", "ise"),
            "'ise' is not one of setpoint-ise, setpoint-iae, load-iae, load-ise, load-ie");
  EXPECT_EQ(Set(o, "mt", "0.9"), "must be >= 1, got 0.9");
  EXPECT_EQ(Set(o, "tradeoff-points", "1"), "must be in [2, 1000], got 1");
  EXPECT_EQ(o.tuning.tradeoff_points, 4) << "a refused text sets nothing";
}

TEST(RecordingSettings, ABadTextIsRefusedInTheFlagsWordsAndSetsNothing) {
  RecordingOptions o;
  EXPECT_EQ(Set(o, "ms", "0.5"), "must be in [1.0001, 100], got 0.5");
  EXPECT_EQ(o.tuning.tuning.ms_limit, TuningSettings{}.tuning.ms_limit);
  EXPECT_EQ(Set(o, "max-delay-s", "soon"), "'soon' is not a number");
  EXPECT_FALSE(o.fit.max_delay_s.has_value());
  EXPECT_EQ(Set(o, "population", "2.5"), "'2.5' is not an integer");
  EXPECT_EQ(Set(o, "orders", "1,4"), "must be in [1, 3], got 4");
  EXPECT_TRUE(o.fit.structures.orders.empty());
  EXPECT_THAT(Set(o, "structures", "P1D,P9D"),
              ::testing::StartsWith("'P9D' is not auto or a structure"));
  EXPECT_EQ(o.fit.structures.structures, FitSettings{}.structures.structures);
  EXPECT_EQ(Set(o, "robust-objective", "median"), "'median' is not one of max, mean");
  EXPECT_EQ(Set(o, "robust", "maybe"), "'maybe' is not true or false");
}

TEST(RecordingSettings, NamesAreUniqueAndNoneIsTheThreads) {
  std::set<std::string_view> names;
  for (const RecordingSetting& s : RecordingSettings()) {
    EXPECT_TRUE(names.insert(s.name).second) << s.name;
  }
  // Each recording runs on one thread: the tuning's --threads is batch's --jobs.
  EXPECT_EQ(FindRecordingSetting("threads"), nullptr);
  EXPECT_EQ(FindRecordingSetting("ms")->step, Step::kTune);
  EXPECT_EQ(FindRecordingSetting("data-Ts")->step, Step::kFit);
  EXPECT_EQ(FindRecordingSetting("prefix")->step, Step::kExport);
}

}  // namespace
}  // namespace identune::workflow

namespace identune::workflow {
namespace {

TEST(BatchSettingsOf, ReadsBatchsArgumentsByTheSettingsNames) {
  const BatchSettings b =
      BatchSettingsOf({"--tune", "--export", "--ms=1.3", "--structures=P1D,P2D", "--Ts=0.002"});
  EXPECT_TRUE(b.tune);
  EXPECT_TRUE(b.exported);
  EXPECT_EQ(b.recording.tuning.tuning.ms_limit, 1.3);
  EXPECT_EQ(b.recording.fit.structures.structures, (std::vector<std::string>{"P1D", "P2D"}));
  EXPECT_TRUE(b.recording.tuning.Ts_given);
  EXPECT_EQ(b.given, (std::map<std::string, std::string>{
                         {"ms", "1.3"}, {"structures", "P1D,P2D"}, {"Ts", "0.002"}}));
  EXPECT_EQ(b.steps.at("ms"), Step::kTune);
  EXPECT_EQ(b.steps.size(), RecordingSettings().size());
}

TEST(BatchSettingsOf, RefusesABadArgumentInBatchsTerms) {
  using ::testing::ThrowsMessage;
  EXPECT_THAT(
      [] {
        BatchSettingsOf({"--tune", "--tf=0.01"});
      },
      ThrowsMessage<InvalidInput>("--tf: needs a measurement filter (--filter 1 or 2)"));
  EXPECT_THAT([] { BatchSettingsOf({"--max-delay-s=-1"}); },
              ThrowsMessage<InvalidInput>("--max-delay-s: must be >= 0, got -1"));
  EXPECT_THAT([] { BatchSettingsOf({"--robust-loss=tukey:1"}); },
              ThrowsMessage<InvalidInput>(
                  "--robust-loss: 'tukey:1' is not none, huber:SCALE or cauchy:SCALE"));
  EXPECT_THAT([] { BatchSettingsOf({"--threads=2"}); },
              ThrowsMessage<InvalidInput>("batch: --threads=2: not an option of a recording"));
  EXPECT_THAT([] { BatchSettingsOf({"--export"}); },
              ThrowsMessage<InvalidInput>("--export requires --tune"));
}

}  // namespace
}  // namespace identune::workflow
