#include "identune/ident/csv_reader.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "identune/analysis/error.h"

namespace identune::ident {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;
using ::testing::ThrowsMessage;

// n data rows "time<sep>u<sep>y" with time = k / 100, u = k % 3 and y = k / 2, LF ends.
std::string Rows(int n, std::string_view separator = ",", int first = 0) {
  std::string text;
  for (int k = first; k < first + n; ++k) {
    text += fmt::format("{}{}{}{}{}\n", k / 100.0, separator, k % 3, separator, k / 2.0);
  }
  return text;
}

IoData Parse(std::string_view text, const CsvOptions& options = {}) {
  return ParseCsv(text, "x.csv", options);
}

// Writes `content` to a fresh file under the test temporary directory.
std::filesystem::path WriteTempFile(const std::string& name, std::string_view content) {
  std::filesystem::path path = std::filesystem::path(::testing::TempDir()) / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
  return path;
}

// --- what is read ----------------------------------------------------------------------

TEST(CsvReader, ReadsTimeInputAndOutputColumns) {
  const IoData data = Parse("time,u,y\n" + Rows(12));
  ASSERT_EQ(data.size(), 12U);
  EXPECT_DOUBLE_EQ(data.time()[5], 0.05);
  EXPECT_DOUBLE_EQ(data.u()[5], 2.0);
  EXPECT_DOUBLE_EQ(data.y()[11], 5.5);
  EXPECT_NEAR(data.Ts(), 0.01, 1e-15);
  EXPECT_EQ(data.time_name(), "time");
  EXPECT_EQ(data.input_name(), "u");
  EXPECT_EQ(data.output_name(), "y");
}

TEST(CsvReader, SelectsConfiguredColumnsInAnyOrderAndIgnoresOthers) {
  std::string text = "note,speed,t,volts\n";
  for (int k = 0; k < 10; ++k) {
    text += fmt::format("{},{},{},{}\n", k == 3 ? "nan or text" : "ok", 10 * k, k, -k);
  }
  const IoData data =
      Parse(text, {.time_column = "t", .input_column = "volts", .output_column = "speed"});
  EXPECT_DOUBLE_EQ(data.u()[4], -4.0);
  EXPECT_DOUBLE_EQ(data.y()[4], 40.0);
  EXPECT_DOUBLE_EQ(data.time()[9], 9.0);
  EXPECT_EQ(data.input_name(), "volts");
  EXPECT_EQ(data.output_name(), "speed");
  EXPECT_EQ(data.time_name(), "t");
}

TEST(CsvReader, AcceptsSemicolonSeparatorWithDecimalComma) {
  std::string rows = Rows(10, ";");
  std::replace(rows.begin(), rows.end(), '.', ',');
  const IoData data = Parse("time;u;y\n" + rows);
  EXPECT_DOUBLE_EQ(data.time()[3], 0.03);
  EXPECT_DOUBLE_EQ(data.y()[3], 1.5);
}

TEST(CsvReader, AcceptsDecimalPointWithSemicolonSeparator) {
  const IoData data = Parse("time;u;y\n" + Rows(10, ";"));
  EXPECT_DOUBLE_EQ(data.y()[3], 1.5);
}

TEST(CsvReader, AcceptsTabSeparatorWithDecimalComma) {
  std::string rows = Rows(10, "\t");
  std::replace(rows.begin(), rows.end(), '.', ',');
  const IoData data = Parse("time\tu [V]\ty\n" + rows);
  EXPECT_DOUBLE_EQ(data.time()[7], 0.07);
  EXPECT_DOUBLE_EQ(data.y()[7], 3.5);
  EXPECT_EQ(data.input_unit(), "V");
}

TEST(CsvReader, ReadsDecimalCommaAsSeparatorWhenCommasSeparate) {
  // "0,5" in a comma-separated file is two cells, so the row has one cell too many.
  EXPECT_THAT([] { Parse("time,u,y\n0,1,0,5\n"); },
              ThrowsMessage<InvalidInput>(
                  HasSubstr("x.csv:2: expected 3 cells as in the header, found 4")));
}

TEST(CsvReader, SkipsUtf8ByteOrderMark) {
  const IoData data = Parse("\xEF\xBB\xBFtime,u,y\n" + Rows(10));
  EXPECT_EQ(data.time_name(), "time");
  EXPECT_DOUBLE_EQ(data.time()[1], 0.01);
}

TEST(CsvReader, AcceptsCrlfLineEnds) {
  std::string text = "time,u,y\r\n";
  for (int k = 0; k < 10; ++k) text += fmt::format("{},{},{}\r\n", k, k % 2, 2 * k);
  const IoData data = Parse(text);
  ASSERT_EQ(data.size(), 10U);
  EXPECT_DOUBLE_EQ(data.y()[9], 18.0);
  text += "10,1,bad\r\n";
  EXPECT_THAT([&] { Parse(text); },
              ThrowsMessage<InvalidInput>(HasSubstr("x.csv:12: column 'y': 'bad' is not")));
}

TEST(CsvReader, AcceptsLastRowWithoutLineEnd) {
  std::string text = "time,u,y\n" + Rows(10);
  text.pop_back();
  EXPECT_DOUBLE_EQ(Parse(text).y()[9], 4.5);
}

TEST(CsvReader, SkipsBlankAndCommentLinesAnywhereAndCountsThemInLineNumbers) {
  const std::string text =
      "# recorded 2024-05-01 on rig 3\n"  // line 1
      "\n"                                // line 2
      "   # time in seconds\n"            // line 3
      "time,u,y\n"                        // line 4
      + Rows(5) +                         // lines 5-9
      "  \t \n"                           // line 10
      "# halfway\n"                       // line 11
      + Rows(5, ",", 5) +                 // lines 12-16
      "\n";
  const IoData data = Parse(text);
  ASSERT_EQ(data.size(), 10U);
  EXPECT_DOUBLE_EQ(data.time()[9], 0.09);
  EXPECT_THAT([&] { Parse(text + "0.10,1,oops\n"); },
              ThrowsMessage<InvalidInput>(HasSubstr("x.csv:18: column 'y': 'oops'")));
}

TEST(CsvReader, ReadsAFileLongerThanItsReadChunkAsTheWholeText) {
  // ReadCsv streams the file in 4 MiB chunks; 300 000 rows (about 7 MB) with comment and
  // blank lines between chunk boundaries, CRLF rows in the second half, read exactly as
  // ParseCsv reads the whole text, line numbers included.
  std::string second = Rows(150000, ",", 150000);
  for (std::size_t at = second.find('\n', second.size() / 2); at != std::string::npos;
       at = second.find('\n', at + 2)) {
    second.replace(at, 1, "\r\n");
  }
  const std::string text =
      "# rig 3\ntime,u,y\n" + Rows(150000) + "# halfway\n\n" + second + "# end";
  const std::filesystem::path path = WriteTempFile("long.csv", text);
  const IoData streamed = ReadCsv(path);
  const IoData whole = ParseCsv(text, path.string());
  ASSERT_EQ(streamed.size(), 300000U);
  EXPECT_EQ(streamed.time(), whole.time());
  EXPECT_EQ(streamed.u(), whole.u());
  EXPECT_EQ(streamed.y(), whole.y());
  // A bad cell far beyond the first chunk is named by its line: 2 header lines, 150 000
  // rows, 2 skipped lines, then row 200 000 (0-based) on line 2 + 150000 + 2 + 50001.
  std::string bad = text;
  const std::string row = fmt::format("{},{},{}\n", 200000 / 100.0, 200000 % 3, 200000 / 2.0);
  bad.replace(bad.find(row), row.size(), "2000,2,oops\n");
  EXPECT_THAT([&] { ReadCsv(WriteTempFile("long_bad.csv", bad)); },
              ThrowsMessage<InvalidInput>(HasSubstr(":200005: column 'y': 'oops'")));
  // So is a sampling gap after the skipped lines (the row lines are not stored per row).
  std::string gap = text;
  const std::string late = fmt::format("{},{},{}\r\n", 250000 / 100.0, 250000 % 3, 250000 / 2.0);
  gap.replace(gap.find(late), late.size(),
              fmt::format("{},{},{}\r\n", 250000.5 / 100.0, 250000 % 3, 250000 / 2.0));
  EXPECT_THAT([&] { ReadCsv(WriteTempFile("long_gap.csv", gap)); },
              ThrowsMessage<InvalidInput>(HasSubstr("at line 250005 differs")));
}

TEST(CsvReader, ReadsUnitsInBracketsOrParenthesesFromTheHeader) {
  const IoData data = Parse("time [s],u [V],y (rad/s)\n" + Rows(10));
  EXPECT_EQ(data.time_name(), "time");
  EXPECT_EQ(data.input_name(), "u");
  EXPECT_EQ(data.input_unit(), "V");
  EXPECT_EQ(data.output_name(), "y");
  EXPECT_EQ(data.output_unit(), "rad/s");
  const IoData tight = Parse("time,u[%],y( m )\n" + Rows(10));
  EXPECT_EQ(tight.input_unit(), "%");
  EXPECT_EQ(tight.output_unit(), "m");
}

TEST(CsvReader, AcceptsDoubleQuotedHeaderCellsHoldingTheSeparator) {
  std::string text = "\"time\",\"u [V]\",\"speed, filtered (rad/s)\",\"a \"\"quoted\"\" y\"\n";
  for (int k = 0; k < 10; ++k) text += fmt::format("{},1,{},{}\n", k, k, -k);
  const IoData data = Parse(text, {.output_column = "speed, filtered"});
  EXPECT_EQ(data.input_unit(), "V");
  EXPECT_EQ(data.output_name(), "speed, filtered");
  EXPECT_EQ(data.output_unit(), "rad/s");
  EXPECT_DOUBLE_EQ(data.y()[6], 6.0);
}

TEST(CsvReader, UnescapesDoubledQuotesInHeaderNames) {
  std::string text = "time,u,\"a \"\"b\"\"\"\n";
  for (int k = 0; k < 10; ++k) text += fmt::format("{},0,{}\n", k, k);
  EXPECT_EQ(Parse(text, {.output_column = "a \"b\""}).output_name(), "a \"b\"");
}

TEST(CsvReader, SkipsSemicolonInsideQuotesWhenDetectingTheSeparator) {
  std::string text = "time,u,\"y; filtered\"\n";
  for (int k = 0; k < 10; ++k) text += fmt::format("{},0.5,{}\n", k, k);
  const IoData data = Parse(text, {.output_column = "y; filtered"});
  EXPECT_DOUBLE_EQ(data.u()[0], 0.5);
}

TEST(CsvReader, TrimsSpacesAroundNamesAndNumbersAndAcceptsLeadingPlus) {
  std::string text = "  time , u ,y  \n";
  for (int k = 0; k < 10; ++k) text += fmt::format(" {} ,  +{}  , {}\n", k, k + 0.5, -k);
  const IoData data = Parse(text);
  EXPECT_DOUBLE_EQ(data.u()[2], 2.5);
  EXPECT_DOUBLE_EQ(data.y()[2], -2.0);
}

TEST(CsvReader, AcceptsScientificNotationAndQuotedNumbers) {
  std::string text = "time,u,y\n";
  for (int k = 0; k < 9; ++k) text += fmt::format("{},1,{}\n", k, k);
  text += "9,\"2.5E-3\",.5e1\n";
  const IoData data = Parse(text);
  EXPECT_DOUBLE_EQ(data.u()[9], 0.0025);
  EXPECT_DOUBLE_EQ(data.y()[9], 5.0);
}

TEST(CsvReader, MatchesColumnNamesCaseSensitively) {
  EXPECT_THAT([] { Parse("Time,U,y\n" + Rows(10)); },
              ThrowsMessage<InvalidInput>(
                  HasSubstr("x.csv: column 'u' not found (header has: Time, U, y)")));
}

TEST(CsvReader, NamesTheMissingColumnAndListsTheHeader) {
  EXPECT_THAT(
      [] { Parse("time,volts,speed\n" + Rows(10)); },
      ThrowsMessage<InvalidInput>("x.csv: column 'u' not found (header has: time, volts, speed)"));
  EXPECT_THAT([] { Parse("time,volts,speed\n" + Rows(10), {.input_column = "volts"}); },
              ThrowsMessage<InvalidInput>(HasSubstr("column 'y' not found")));
}

TEST(CsvReader, RejectsASelectedColumnThatAppearsTwice) {
  EXPECT_THAT([] { Parse("time,y,u,y\n0,1,2,3\n"); },
              ThrowsMessage<InvalidInput>(
                  HasSubstr("x.csv:1: column 'y' appears twice in the header (cells 2 and 4)")));
}

// --- time and sample time ----------------------------------------------------------------

TEST(CsvReader, TimesSamplesWithTsWhenThereIsNoTimeColumn) {
  std::string text = "u,y\n";
  for (int k = 0; k < 10; ++k) text += fmt::format("{},{}\n", k, 2 * k);
  const IoData data = Parse(text, {.Ts = 0.5});
  EXPECT_DOUBLE_EQ(data.Ts(), 0.5);
  EXPECT_DOUBLE_EQ(data.time()[3], 1.5);
  EXPECT_DOUBLE_EQ(data.y()[3], 6.0);
}

TEST(CsvReader, RequiresTsWhenThereIsNoTimeColumn) {
  EXPECT_THAT([] { Parse("u,y\n1,2\n"); },
              ThrowsMessage<InvalidInput>(
                  AllOf(StartsWith("x.csv: column 'time' not found (header has: u, y)"),
                        HasSubstr("CsvOptions::Ts is needed"))));
}

TEST(CsvReader, IgnoresTheTimeColumnWhenItsNameIsEmpty) {
  std::string text = "time,u,y\n";
  for (int k = 0; k < 10; ++k) text += fmt::format("{},{},{}\n", 100 + 3 * k, k, k);
  const IoData data = Parse(text, {.time_column = "", .Ts = 0.1});
  EXPECT_DOUBLE_EQ(data.time()[0], 0.0);
  EXPECT_DOUBLE_EQ(data.Ts(), 0.1);
  EXPECT_THAT([&] { Parse(text, {.time_column = ""}); },
              ThrowsMessage<InvalidInput>(HasSubstr("no time column selected")));
}

TEST(CsvReader, AcceptsTsThatAgreesWithTheTimeColumnWithinOnePercent) {
  const IoData data = Parse("time,u,y\n" + Rows(10), {.Ts = 0.01009});
  EXPECT_NEAR(data.Ts(), 0.01, 1e-15);  // the time column's value
}

TEST(CsvReader, RejectsTsThatDisagreesWithTheTimeColumn) {
  EXPECT_THAT([] { Parse("time,u,y\n" + Rows(10), {.Ts = 0.02}); },
              ThrowsMessage<InvalidInput>(
                  HasSubstr("x.csv: the given Ts 0.02 s disagrees with the time column's sample "
                            "time 0.01 s by more than 1 %")));
}

TEST(CsvReader, RejectsRepeatedTimeNamingBothLines) {
  std::string text = "time,u,y\n" + Rows(5);  // lines 2-6, the last at time 0.04
  text += "# a comment\n";                    // line 7
  text += "0.04,1,1\n";                       // line 8
  text += Rows(5, ",", 6);
  EXPECT_THAT([&] { Parse(text); },
              ThrowsMessage<InvalidInput>(
                  "x.csv:8: time 0.04 is not greater than the previous 0.04 on line 6"));
}

TEST(CsvReader, RejectsDecreasingTime) {
  const std::string text = "time,u,y\n" + Rows(6) + "0.02,0,0\n" + Rows(6, ",", 7);
  EXPECT_THAT([&] { Parse(text); },
              ThrowsMessage<InvalidInput>(
                  HasSubstr("x.csv:8: time 0.02 is not greater than the previous 0.05 on line 7")));
}

TEST(CsvReader, RejectsNonUniformSamplingNamingTheLine) {
  // Rows on lines 2..101 at 1 ms, except that from line 57 on the time jumps by 2 ms more.
  std::string text = "time,u,y\n";
  for (int row = 0; row < 100; ++row) {
    const int step_index = row < 55 ? row : row + 2;
    text += fmt::format("{},{},{}\n", step_index / 1000.0, row % 2, row);
  }
  EXPECT_THAT([&] { Parse(text); },
              ThrowsMessage<InvalidInput>(
                  "x.csv: sampling is not uniform: step 0.003 s at line 57 differs from the "
                  "median step 0.001 s by more than 1 %"));
}

// --- cells ------------------------------------------------------------------------------

TEST(CsvReader, RejectsCellThatIsNotANumberNamingLineAndColumn) {
  const std::string text = "time,u,y\n" + Rows(3) + "0.03,1,abc\n" + Rows(10, ",", 4);
  EXPECT_THAT([&] { Parse(text); },
              ThrowsMessage<InvalidInput>("x.csv:5: column 'y': 'abc' is not a number"));
}

TEST(CsvReader, RejectsMalformedNumbers) {
  for (const std::string cell : {"", "+", "+-1", "1.5x", "--2", "0x10", "1e", "1 2"}) {
    const std::string text = "time,u,y\n0," + cell + ",0\n" + Rows(10, ",", 1);
    EXPECT_THAT([&] { Parse(text); }, ThrowsMessage<InvalidInput>(fmt::format(
                                          "x.csv:2: column 'u': '{}' is not a number", cell)))
        << "cell '" << cell << "'";
  }
}

TEST(CsvReader, RejectsNanAndInfinityAsNotFinite) {
  for (const std::string cell : {"nan", "NaN", "inf", "-Infinity", "+inf"}) {
    const std::string text = "time,u,y\n" + Rows(4) + "0.04,1," + cell + "\n" + Rows(6, ",", 5);
    EXPECT_THAT([&] { Parse(text); },
                ThrowsMessage<InvalidInput>(
                    fmt::format("x.csv:6: column 'y': '{}' is not a finite number", cell)))
        << "cell '" << cell << "'";
  }
}

TEST(CsvReader, RejectsNumbersOutsideTheRangeOfADouble) {
  const std::string text = "time,u,y\n0,1e400,0\n" + Rows(10, ",", 1);
  EXPECT_THAT([&] { Parse(text); },
              ThrowsMessage<InvalidInput>(HasSubstr("'1e400' is out of the range of a double")));
}

TEST(CsvReader, TruncatesLongCellsInMessages) {
  const std::string cell(100, 'x');
  const std::string text = "time,u,y\n0,1," + cell + "\n" + Rows(10, ",", 1);
  EXPECT_THAT([&] { Parse(text); },
              ThrowsMessage<InvalidInput>(AllOf(HasSubstr("'" + std::string(40, 'x') + "...'"),
                                                Not(HasSubstr(std::string(41, 'x'))))));
}

TEST(CsvReader, RejectsRowsWithFewerOrMoreCellsThanTheHeader) {
  EXPECT_THAT([] { Parse("time,u,y\n" + Rows(2) + "0.02,1\n" + Rows(10, ",", 3)); },
              ThrowsMessage<InvalidInput>("x.csv:4: expected 3 cells as in the header, found 2"));
  EXPECT_THAT([] { Parse("time,u,y\n" + Rows(2) + "0.02,1,2,\n" + Rows(10, ",", 3)); },
              ThrowsMessage<InvalidInput>("x.csv:4: expected 3 cells as in the header, found 4"));
}

TEST(CsvReader, RejectsAnUnclosedQuote) {
  EXPECT_THAT([] { Parse("time,u,y\n0,\"1,2\n" + Rows(10, ",", 1)); },
              ThrowsMessage<InvalidInput>("x.csv:2: a double quote is not closed"));
}

// --- whole-file problems ---------------------------------------------------------------

TEST(CsvReader, RejectsAnEmptyFile) {
  for (const std::string text : {"", "\xEF\xBB\xBF", " \r\n\n\t\n"}) {
    EXPECT_THAT([&] { Parse(text); }, ThrowsMessage<InvalidInput>("x.csv: empty file"));
  }
}

TEST(CsvReader, RejectsAFileOfOnlyComments) {
  EXPECT_THAT([] { Parse("# nothing\n\n# here\n"); },
              ThrowsMessage<InvalidInput>(HasSubstr("x.csv: no header row")));
}

TEST(CsvReader, RejectsAHeaderWithoutDataRows) {
  EXPECT_THAT([] { Parse("time,u,y\n\n# no data\n"); },
              ThrowsMessage<InvalidInput>("x.csv: no data rows"));
}

TEST(CsvReader, RejectsFewerRowsThanTheMinimumNumberOfSamples) {
  EXPECT_THAT([] { Parse("time,u,y\n" + Rows(4)); },
              ThrowsMessage<InvalidInput>("x.csv: too few samples: 4, at least 10 are needed"));
}

TEST(CsvReader, RejectsBinaryContentAsNotText) {
  std::string text = "time,u,y\n0,";
  text += '\0';
  text += ",1\n";
  EXPECT_THAT([&] { Parse(text); },
              ThrowsMessage<InvalidInput>(HasSubstr("x.csv: not a text file")));
}

TEST(CsvReader, ReadsOneColumnAsBothSignalsWhenAskedTo) {
  // simulate --input FILE needs only an input column; the reader serves it this way.
  const std::string text = "time,u\n" + [] {
    std::string rows;
    for (int k = 0; k < 12; ++k) rows += std::to_string(k) + "," + std::to_string(2 * k) + "\n";
    return rows;
  }();
  const IoData data = Parse(text, {.output_column = "u"});
  ASSERT_EQ(data.size(), 12u);
  EXPECT_EQ(data.u(), data.y());
  EXPECT_EQ(data.u()[5], 10.0);
}

TEST(CsvReader, RejectsInvalidOptions) {
  const std::string text = "time,u,y\n" + Rows(10);
  EXPECT_THAT([&] { Parse(text, {.input_column = ""}); },
              ThrowsMessage<InvalidInput>(HasSubstr("the input column is empty")));
  EXPECT_THAT([&] { Parse(text, {.time_column = "u"}); },
              ThrowsMessage<InvalidInput>(HasSubstr("selected both as time and as a signal")));
  EXPECT_THAT([&] { Parse(text, {.Ts = 0.0}); },
              ThrowsMessage<InvalidInput>(HasSubstr("Ts must be positive and finite, got 0 s")));
}

// --- files ------------------------------------------------------------------------------

TEST(CsvReader, ReadsAFileAndNamesItInMessages) {
  const std::filesystem::path good = WriteTempFile("csv_reader_good.csv", "time,u,y\n" + Rows(20));
  const IoData data = ReadCsv(good);
  EXPECT_EQ(data.size(), 20U);
  EXPECT_DOUBLE_EQ(data.y()[19], 9.5);

  const std::filesystem::path bad =
      WriteTempFile("csv_reader_bad.csv", "time,u,y\n" + Rows(3) + "0.03,1,?\n");
  EXPECT_THAT([&] { ReadCsv(bad); },
              ThrowsMessage<InvalidInput>(bad.string() + ":5: column 'y': '?' is not a number"));
}

TEST(CsvReader, ReadsAFileLargerThanOneReadChunk) {
  const std::filesystem::path path =
      WriteTempFile("csv_reader_large.csv", "time,u,y\n" + Rows(20000));
  const IoData data = ReadCsv(path);
  ASSERT_EQ(data.size(), 20000U);
  EXPECT_DOUBLE_EQ(data.y()[19999], 9999.5);
}

TEST(CsvReader, ThrowsFileErrorForAFileThatCannotBeOpened) {
  const std::filesystem::path missing =
      std::filesystem::path(::testing::TempDir()) / "csv_reader_does_not_exist.csv";
  EXPECT_THAT(
      [&] { ReadCsv(missing); },
      ThrowsMessage<FileError>(AllOf(StartsWith(missing.string()), HasSubstr("cannot open"))));
  EXPECT_THAT([] { ReadCsv(::testing::TempDir()); },
              ThrowsMessage<FileError>(HasSubstr("is a directory")));
}

}  // namespace
}  // namespace identune::ident
