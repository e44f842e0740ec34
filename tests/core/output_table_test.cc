#include "stemcut/core/output_table.h"

#include <gtest/gtest.h>

namespace stemcut {
namespace {

TEST(OutputTable, RendersTheSameColumnsInEveryFormat) {
  OutputTable t;
  t.columns = {"spot_diameter_mm", "n", "agrees", "notes", "pierce_time_s"};
  t.AddRow({0.71, 10LL, true, std::string("best, of 7"), Cell()});
  EXPECT_EQ(ToCsv(t),
            "spot_diameter_mm,n,agrees,notes,pierce_time_s\n0.71,10,true,\"best, of 7\",\n");
  const auto j = ToJsonRows(t);
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["spot_diameter_mm"], 0.71);
  EXPECT_EQ(j[0]["n"], 10);
  EXPECT_EQ(j[0]["agrees"], true);
  EXPECT_TRUE(j[0]["pierce_time_s"].is_null());
  EXPECT_EQ(ToMarkdown(t),
            "| spot_diameter_mm | n | agrees | notes | pierce_time_s |\n|---|---|---|---|---|\n"
            "| 0.71 | 10 | true | best, of 7 |  |\n");
  EXPECT_THROW(t.AddRow({1.0}), std::logic_error);
}

TEST(OutputFormat, ToStringFromStringRoundTrip) {
  for (OutputFormat f :
       {OutputFormat::kCsv, OutputFormat::kJson, OutputFormat::kMd, OutputFormat::kText}) {
    OutputFormat back = OutputFormat::kText;
    ASSERT_TRUE(FromString(ToString(f), &back));
    EXPECT_EQ(back, f);
  }
  OutputFormat f;
  EXPECT_FALSE(FromString("xml", &f));
}

}  // namespace
}  // namespace stemcut
