#include "stemcut/core/number.h"

#include <gtest/gtest.h>

namespace stemcut {
namespace {

TEST(ParseNumber, KeepsTheRoundingOfTheWrittenDigits) {
  auto p = ParseNumber("2.27");
  ASSERT_EQ(p.status, NumberStatus::kOk);
  EXPECT_DOUBLE_EQ(p.number.value, 2.27);
  EXPECT_DOUBLE_EQ(p.number.half_unit, 0.005);
  EXPECT_DOUBLE_EQ(ParseNumber("32").number.half_unit, 0.5);
  EXPECT_DOUBLE_EQ(ParseNumber("32.0").number.half_unit, 0.05);
  EXPECT_DOUBLE_EQ(ParseNumber("07.33").number.value, 7.33);
  EXPECT_DOUBLE_EQ(ParseNumber("1.5e-3").number.value, 0.0015);
  EXPECT_DOUBLE_EQ(ParseNumber("1.5e-3").number.half_unit, 0.00005);
  EXPECT_DOUBLE_EQ(ParseNumber(" +4 ").number.value, 4.0);
  EXPECT_DOUBLE_EQ(ParseNumber("-0.5").number.value, -0.5);
}

TEST(ParseNumber, RejectsWhatIsNotADecimalNumber) {
  for (const char* text : {"abc", "1.2.3", "1,5", "0x10", "1e", "e5", ".", "2 mm", "--1"}) {
    EXPECT_EQ(ParseNumber(text).status, NumberStatus::kNotANumber) << text;
  }
  EXPECT_EQ(ParseNumber("").status, NumberStatus::kEmpty);
  EXPECT_EQ(ParseNumber("   ").status, NumberStatus::kEmpty);
}

TEST(ParseNumber, NanAndInfinityAreNotFinite) {
  for (const char* text : {"nan", "NaN", "-nan", "inf", "-Inf", "infinity", "1e999"}) {
    EXPECT_EQ(ParseNumber(text).status, NumberStatus::kNotFinite) << text;
  }
}

TEST(ParseCount, AcceptsOnlyWholeNonNegativeNumbers) {
  EXPECT_EQ(ParseCount("10"), 10);
  EXPECT_EQ(ParseCount(" 3 "), 3);
  EXPECT_FALSE(ParseCount("-1"));
  EXPECT_FALSE(ParseCount("2.5"));
  EXPECT_FALSE(ParseCount(""));
}

TEST(Format, IsFixedAndRoundTrips) {
  EXPECT_EQ(FormatShortest(0.1), "0.1");
  EXPECT_EQ(FormatShortest(2.88), "2.88");
  EXPECT_EQ(FormatFixed(2.0, 2), "2.00");
  EXPECT_EQ(FormatSignificant(0.272406, 3), "0.272");
  const double x = 0.1 + 0.2;
  EXPECT_EQ(std::stod(FormatShortest(x)), x);
}

}  // namespace
}  // namespace stemcut
