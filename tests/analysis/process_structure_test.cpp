// The nine process-model structures and their MATLAB idproc codes.
#include "identune/analysis/process_structure.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace {

using identune::analysis::AllProcessStructures;
using identune::analysis::ProcessStructure;

TEST(ProcessStructure, CodesRoundTripAndAreTheNineOfTheIssue) {
  std::vector<std::string> codes;
  for (const ProcessStructure& s : AllProcessStructures()) {
    codes.push_back(s.Code());
    ASSERT_TRUE(ProcessStructure::Parse(s.Code()).has_value()) << s.Code();
    EXPECT_EQ(*ProcessStructure::Parse(s.Code()), s);
    EXPECT_TRUE(s.IsValid(nullptr));
  }
  EXPECT_EQ(codes, (std::vector<std::string>{"P1D", "P2D", "P3D", "P1DZ", "P2DZ", "P3DZ", "P0DI",
                                             "P1DI", "P2DI"}));
}

TEST(ProcessStructure, RefusesCodesOutsideTheFamily) {
  for (const char* code : {"P0D", "P4D", "P1DZI", "p1d", "P1", "P1DIZ", "", "P2DZ "}) {
    EXPECT_FALSE(ProcessStructure::Parse(code).has_value()) << code;
  }
  std::string why;
  EXPECT_FALSE((ProcessStructure{1, true, true}.IsValid(&why)));
  EXPECT_NE(why.find("P1DZI is not a process-model structure"), std::string::npos) << why;
}

TEST(ProcessStructure, OrderDegreeAndSeed) {
  const ProcessStructure p1di = *ProcessStructure::Parse("P1DI");
  EXPECT_EQ(p1di.order(), 1);
  EXPECT_EQ(p1di.denominator_degree(), 2);
  EXPECT_EQ(p1di.Seed()->Code(), "P0DI");
  EXPECT_FALSE(ProcessStructure::Parse("P0DI")->Seed().has_value());
  EXPECT_FALSE(ProcessStructure::Parse("P1D")->Seed().has_value());
  EXPECT_EQ(ProcessStructure::Parse("P3D")->Seed()->Code(), "P2D");
  EXPECT_EQ(ProcessStructure::Parse("P2DZ")->Seed()->Code(), "P2D");
  EXPECT_EQ(ProcessStructure::Parse("P2DI")->Seed()->Code(), "P1DI");
}

}  // namespace
