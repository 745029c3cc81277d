// FormatJson (cli/src/json_util.h): the text of every JSON file identune writes.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "identune/workflow/json_util.h"

namespace {

using identune::workflow::FormatJson;

// Significant digits of a number's text: "-1.25e-07" has 3, "1200" has 2.
int SignificantDigits(const std::string& text) {
  std::string digits;
  for (const char c : text) {
    if (c == 'e' || c == 'E') break;
    if (c < '0' || c > '9' || (digits.empty() && c == '0')) continue;
    digits += c;
  }
  while (!digits.empty() && digits.back() == '0') digits.pop_back();
  return static_cast<int>(digits.size());
}

TEST(FormatJson, EveryDoubleReadsBackBitIdenticalInItsShortestText) {
  std::mt19937_64 rng(7);
  nlohmann::json values = nlohmann::json::array();
  std::vector<double> expected;
  while (expected.size() < 20000) {
    // Random bit patterns cover every exponent, subnormals included; plus short decimals.
    double x = std::bit_cast<double>(rng());
    if (expected.size() % 4 == 0) x = static_cast<double>(rng() % 100000) / 1000.0;
    if (!std::isfinite(x)) continue;
    expected.push_back(x);
    values.push_back(x);
  }
  const std::string text = FormatJson(values);
  const nlohmann::json back = nlohmann::json::parse(text);
  ASSERT_EQ(back.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const double x = back[i].get<double>();
    ASSERT_EQ(std::bit_cast<std::uint64_t>(x), std::bit_cast<std::uint64_t>(expected[i])) << i;
    // Shortest: one significant digit fewer no longer reads back (an independent check,
    // by printf-style rounding, of fmt's shortest form).
    const std::string own = FormatJson(nlohmann::json(expected[i]));
    const int digits = SignificantDigits(own);
    if (digits > 1) {
      const std::string shorter = fmt::format("{:.{}e}", expected[i], digits - 2);
      ASSERT_NE(std::strtod(shorter.c_str(), nullptr), expected[i])
          << own << " could be " << shorter;
    }
  }
}

TEST(FormatJson, LaysOutAsNlohmannDumpAndWritesNonFiniteAsNull) {
  const nlohmann::json value = {
      {"name", "a \"quoted\" line\nwith <tags> and \xc3\xa9"},
      {"empty_object", nlohmann::json::object()},
      {"empty_array", nlohmann::json::array()},
      {"nested", {{"flag", true}, {"none", nullptr}, {"count", 42}, {"negative", -7}}},
      {"list", {1, 2, {{"x", 0.5}}, {1.25, -0.75}}}};
  // These floats print alike in both, so the whole text must match dump's byte for byte.
  EXPECT_EQ(FormatJson(value, 1), value.dump(1));
  EXPECT_EQ(FormatJson(value, 2), value.dump(2));
  EXPECT_EQ(FormatJson(value), value.dump());
  const nlohmann::json odd = {std::numeric_limits<double>::quiet_NaN(),
                              std::numeric_limits<double>::infinity(),
                              0.1,
                              1e300,
                              -0.0,
                              2.0};
  EXPECT_EQ(FormatJson(odd), "[null,null,0.1,1e+300,-0,2]");
}

}  // namespace
