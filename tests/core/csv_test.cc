#include "stemcut/core/csv.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "test_util.h"

namespace stemcut {
namespace {

using ::testing::HasSubstr;

std::string MessageOf(const std::string& text) {
  return stemcut::testing::InputErrorMessage([&] { ParseCsv(text, "t.csv"); });
}

TEST(Csv, ParsesHeaderRowsCommentsAndQuotes) {
  const CsvTable t = ParseCsv(
      "\xEF\xBB\xBF# source: a note\r\n"
      "a, b ,c\r\n"
      "\n"
      "1,\"x, \"\"y\"\"\",  3 \r\n"
      "4,\"multi\nline\",6\n",
      "t.csv");
  ASSERT_EQ(t.header, (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(t.header_line, 2);
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0].line, 4);
  EXPECT_EQ(t.rows[0].fields, (std::vector<std::string>{"1", "x, \"y\"", "3"}));
  EXPECT_EQ(t.rows[1].fields[1], "multi\nline");
  EXPECT_EQ(t.rows[1].line, 5);
  EXPECT_EQ(t.comments, (std::vector<std::string>{"source: a note"}));
  EXPECT_EQ(t.Find("c"), 2);
  EXPECT_FALSE(t.Find("d"));
  EXPECT_EQ(t.Where(t.rows[0], 1).ToString(), "t.csv:4:2 (b)");
}

TEST(Csv, NamesTheProblem) {
  EXPECT_EQ(MessageOf(""), "t.csv: empty table: expected a header line and data rows");
  EXPECT_EQ(MessageOf("# only a comment\n\n"),
            "t.csv: empty table: expected a header line and data rows");
  EXPECT_EQ(MessageOf("a,b\n"), "t.csv:1: table has a header but no data rows");
  EXPECT_EQ(MessageOf("a;b;c\n1;2;3\n"),
            "t.csv:1: header is separated by ';'; expected comma-separated columns");
  EXPECT_EQ(MessageOf("a\tb\n1\t2\n"),
            "t.csv:1: header is separated by a tab; expected comma-separated columns");
  EXPECT_EQ(MessageOf("a,b\n1,2\n3\n"),
            "t.csv:3: expected 2 comma-separated fields as in the header, found 1");
  EXPECT_EQ(MessageOf("a,a\n1,2\n"), "t.csv:1:2 (a): duplicate column name 'a'");
  EXPECT_EQ(MessageOf("a,,c\n1,2,3\n"), "t.csv:1:2: empty column name in header");
  EXPECT_THAT(MessageOf("a,b\n1,\"open\n"), HasSubstr("t.csv:2:2: unterminated quoted field"));
}

TEST(Csv, MissingFileAndDirectoryAreInputErrors) {
  EXPECT_THROW(ReadCsvFile("/nonexistent/x.csv"), InputError);
  EXPECT_THROW(ReadCsvFile("/"), InputError);
}

TEST(Csv, RequireNamesTheMissingColumn) {
  const CsvTable t = ParseCsv("a,b\n1,2\n", "t.csv");
  try {
    t.Require("stem_diameter_mm", "stem diameter in mm");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "t.csv:1: missing column 'stem_diameter_mm' (stem diameter in mm)");
  }
}

TEST(Csv, EscapeRoundTrips) {
  EXPECT_EQ(CsvEscape("plain"), "plain");
  EXPECT_EQ(CsvEscape("a,b"), "\"a,b\"");
  EXPECT_EQ(CsvEscape("say \"hi\""), "\"say \"\"hi\"\"\"");
  const std::string text = "x\n" + CsvEscape("a, \"b\"\nc") + "\n";
  EXPECT_EQ(ParseCsv(text, "t").rows[0].fields[0], "a, \"b\"\nc");
}

}  // namespace
}  // namespace stemcut
