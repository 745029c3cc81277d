// report.html's optional parts (workflow/report.h): files without the keys a part shows get
// the page they got before the parts existed, byte for byte; with a key, its part is on the
// page, directives removed. The browser test (tests/report) checks what the parts draw.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "identune/workflow/report.h"
#include "identune/workflow/sha256.h"

namespace {

using identune::workflow::BuildReport;
using identune::workflow::ReportInputs;
using ::testing::HasSubstr;
using ::testing::Not;

ReportInputs OldFiles() {
  return {R"({"identune": "test", "models": [], "note": "</script> stays inside"})",
          R"({"Kp": 1.5396, "Ti": 0.5203, "Td": 0.01808, "b": 1.6685, "N": 10,)"
          R"( "objective": {"ise": 0.0123}})",
          R"({"loop": {"Ms": 1.4, "Mt": 1.1}})", ""};
}

TEST(ReportPage, WithoutTheNewKeysIsByteIdenticalToThePageBeforeThem) {
  // The digest of what `identune report` writes for these files: the page's fixed parts,
  // which the optional ones must leave alone. A deliberate change to the fixed parts changes
  // it (last: the N card saying "N (tuned)" for a tuned N; before that 1b2d8cdf..., the
  // controller's cards naming the objective and the filter, and c85323b's f8ce903a...).
  EXPECT_EQ(identune::workflow::Sha256Hex(BuildReport(OldFiles())),
            "9101fc912cc68a0769284ef1e181fa617680821a0aee6fd7d29b9b8d7a5403a0");
}

TEST(ReportPage, CarriesEachPartOnlyWhereItsKeyIsPresent) {
  const std::string old = BuildReport(OldFiles());
  for (const char* id : {"chart-load", "mks-column", "objectives-table", "chart-tradeoff"}) {
    EXPECT_THAT(old, Not(HasSubstr(id)));
  }
  ReportInputs load = OldFiles();
  load.analysis_json = R"({"loop": {"Ms": 1.4, "Mt": 1.1, "Mks": 17}, "load_response": {}})";
  const std::string with_load = BuildReport(load);
  EXPECT_THAT(with_load, HasSubstr("'chart-load'"));
  EXPECT_THAT(with_load, HasSubstr("'mks-column'"));
  EXPECT_THAT(with_load, Not(HasSubstr("'chart-tradeoff'")));
  EXPECT_THAT(with_load, Not(HasSubstr("'objectives-table'")));
  EXPECT_THAT(with_load, Not(HasSubstr("// @if")));
  EXPECT_THAT(with_load, Not(HasSubstr("// @endif")));
  // A key that is null is absent: an older analysis of the plant alone has "Mks": null.
  ReportInputs null_mks = OldFiles();
  null_mks.analysis_json = R"({"loop": {"Ms": 1.4, "Mt": 1.1, "Mks": null}})";
  EXPECT_THAT(BuildReport(null_mks), Not(HasSubstr("'mks-column'")));
  ReportInputs tuned = OldFiles();
  tuned.gains_json =
      R"({"Kp": 1, "objective": {"name": "load-iae", "values": {}}, "tradeoff": {"points": []}})";
  const std::string with_tradeoff = BuildReport(tuned);
  EXPECT_THAT(with_tradeoff, HasSubstr("'objectives-table'"));
  EXPECT_THAT(with_tradeoff, HasSubstr("'chart-tradeoff'"));
  EXPECT_THAT(with_tradeoff, Not(HasSubstr("'chart-load'")));
}

}  // namespace
