#include "stemcut/trials/table_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "test_util.h"

namespace stemcut {
namespace {

using ::testing::HasSubstr;

TrialSet Read(const std::string& text, ReadReport* report = nullptr) {
  ReadReport local;
  TrialSet set;
  AppendTable(ParseCsv(text, "t.csv"), &set, report ? report : &local);
  return set;
}

std::string ErrorOf(const std::string& text) {
  return stemcut::testing::InputErrorMessage([&] { Read(text); });
}

TEST(TrialTable, ReadsPerTrialRowsAndDerives) {
  const TrialSet set = Read(
      "trial_id,session,experiment,spot_diameter_mm,stem_diameter_mm,pierce_time_s,video,notes\n"
      "a1,s1,spot_fine,0.5,2.2,1.1,a1.mp4,\n"
      "a2,,spot_fine,0.5,2.4,1.2,,\"smoky, discard?\"\n");
  ASSERT_EQ(set.trials.size(), 2u);
  const Trial& t = set.trials[0];
  EXPECT_EQ(t.trial_id, "a1");
  EXPECT_EQ(t.session, "s1");
  EXPECT_EQ(t.experiment, Experiment::kSpotFine);
  EXPECT_EQ(t.video, "a1.mp4");
  EXPECT_EQ(t.where.ToString(), "t.csv:2");
  EXPECT_EQ(set.trials[1].session, "spot_fine") << "session defaults to the experiment";
  EXPECT_EQ(set.trials[1].notes, "smoky, discard?");
  // v_p = 2.2 / 1.1 = 2 mm/s; C_p = 2 · 0.5 = 1 mm²/s.
  const DerivedQuantities d = Derive(t);
  EXPECT_DOUBLE_EQ(*d.pierce_velocity_mm_s, 2.0);
  EXPECT_DOUBLE_EQ(*d.pierce_constant_mm2_s, 1.0);
  EXPECT_FALSE(d.cut_velocity_mm_s);
}

TEST(TrialTable, CutTrialsDeriveCutVelocity) {
  const TrialSet set = Read(
      "trial_id,experiment,spot_diameter_mm,lateral_speed_mm_s,stem_diameter_mm,cut_time_s\n"
      "c1,lateral_speed,0.1,96,2.2,4.4\n");
  const DerivedQuantities d = Derive(set.trials[0]);
  EXPECT_DOUBLE_EQ(*d.cut_velocity_mm_s, 0.5);
  EXPECT_FALSE(d.pierce_constant_mm2_s);
  EXPECT_EQ(*set.trials[0].lateral_speed_mm_s, 96.0);
}

TEST(TrialTable, ReadsSummaryRowsWithTheirRounding) {
  const TrialSet set = Read(
      "session,experiment,spot_diameter_mm,n,stem_diameter_mm,pierce_time_s,pierce_constant_mm2_s,"
      "pierce_constant_mm2_s_sd\n"
      "p,spot_coarse,0.71,10,2.3,0.96,1.72,0.31\n");
  ASSERT_EQ(set.summaries.size(), 1u);
  const SummaryRow& s = set.summaries[0];
  EXPECT_EQ(s.n, 10);
  EXPECT_DOUBLE_EQ(s.mean[Index(Quantity::kStemDiameter)]->half_unit, 0.05);
  EXPECT_DOUBLE_EQ(s.mean[Index(Quantity::kPierceTime)]->value, 0.96);
  EXPECT_DOUBLE_EQ(*s.sd[Index(Quantity::kPierceConstant)], 0.31);
  EXPECT_FALSE(s.mean[Index(Quantity::kCutTime)]);
}

TEST(TrialTable, WarnsAboutUnknownColumns) {
  ReadReport report;
  Read(
      "trial_id,experiment,spot_diameter_mm,stem_diameter_mm,pierce_time_s,operator\n"
      "a,spot_fine,0.5,2.2,1.1,jo\n",
      &report);
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_THAT(report.warnings[0], HasSubstr("t.csv:1:6: ignoring unknown column 'operator'"));
}

TEST(TrialTable, BadInputNamesFileLineAndColumn) {
  const std::string h = "trial_id,experiment,spot_diameter_mm,stem_diameter_mm,pierce_time_s\n";
  EXPECT_EQ(ErrorOf("trial_id,experiment,spot_diameter_mm,pierce_time_s\na,spot_fine,0.5,1\n"),
            "t.csv:1: missing column 'stem_diameter_mm' (stem diameter in mm)");
  EXPECT_EQ(ErrorOf(h + "a,spot_medium,0.5,2.2,1.1\n"),
            "t.csv:2:2 (experiment): unknown experiment 'spot_medium'; expected one of "
            "lateral_speed, spot_coarse, spot_fine, harvest");
  EXPECT_EQ(
      ErrorOf(h + "a,spot_fine,0.5,thick,1.1\n"),
      "t.csv:2:4 (stem_diameter_mm): expected a positive number (stem diameter, mm), got 'thick'");
  EXPECT_EQ(ErrorOf(h + "a,spot_fine,0.5,2.2,NaN\n"),
            "t.csv:2:5 (pierce_time_s): expected a positive number (pierce time, s), got 'NaN' "
            "(NaN/Inf not allowed)");
  EXPECT_EQ(ErrorOf(h + "a,spot_fine,inf,2.2,1\n"),
            "t.csv:2:3 (spot_diameter_mm): expected a positive number (spot diameter, mm), got "
            "'inf' (NaN/Inf not allowed)");
  EXPECT_EQ(
      ErrorOf(h + "a,spot_fine,0,2.2,1\n"),
      "t.csv:2:3 (spot_diameter_mm): expected a positive number (spot diameter, mm), got '0'");
  EXPECT_EQ(ErrorOf(h + "a,spot_fine,0.5,2.2,-1\n"),
            "t.csv:2:5 (pierce_time_s): expected a positive number (pierce time, s), got '-1'");
  EXPECT_EQ(
      ErrorOf(h + "a,spot_fine,0.5,2.2,\n"),
      "t.csv:2:5 (pierce_time_s): missing value: expected a positive number (pierce time, s)");
  EXPECT_EQ(ErrorOf(h + "a,spot_fine,0.5,2.2,1\nb,spot_fine,0.5,2.2,1\na,spot_fine,0.5,2.1,1\n"),
            "t.csv:4:1 (trial_id): duplicate trial_id 'a' (first at t.csv:2)");
  EXPECT_EQ(ErrorOf("trial_id,experiment,spot_diameter_mm,stem_diameter_mm,cut_time_s\n"
                    "a,spot_fine,0.5,2.2,3\n"),
            "t.csv:1: missing column 'pierce_time_s' (spot_fine trials measure it)");
  EXPECT_EQ(ErrorOf("trial_id,experiment,spot_diameter_mm,stem_diameter_mm,cut_time_s\n"
                    "a,lateral_speed,0.5,2.2,3\n"),
            "t.csv:1: missing column 'lateral_speed_mm_s' (lateral_speed trials need the laser's "
            "lateral speed)");
}

TEST(SummaryTable, BadInput) {
  const std::string h = "experiment,spot_diameter_mm,n,stem_diameter_mm,pierce_time_s\n";
  EXPECT_EQ(ErrorOf(h + "spot_fine,0.5,ten,2.2,1.1\n"),
            "t.csv:2:3 (n): expected a whole number of trials >= 1, got 'ten'");
  EXPECT_EQ(ErrorOf(h + "spot_fine,0.5,0,2.2,1.1\n"),
            "t.csv:2:3 (n): expected a whole number of trials >= 1, got '0'");
  EXPECT_EQ(ErrorOf(h + "spot_fine,0.5,10,2.2,1.1\nspot_fine,0.5,10,2.3,1.2\n"),
            "t.csv:3: duplicate setting (same session, experiment, spot diameter and lateral speed "
            "as t.csv:2)");
  EXPECT_EQ(
      ErrorOf("experiment,spot_diameter_mm,n,stem_diameter_mm\nspot_fine,0.5,10,2.2\n"),
      "t.csv:1: missing column 'pierce_time_s' (a summary table needs a time or velocity column)");
}

TEST(TrialTables, DuplicateIdsAcrossFilesAreCaught) {
  const auto dir = stemcut::testing::ScratchDir("dup_across_files");
  const std::string h = "trial_id,experiment,spot_diameter_mm,stem_diameter_mm,pierce_time_s\n";
  const auto a = stemcut::testing::WriteText(dir / "a.csv", h + "x,spot_fine,0.5,2.2,1\n");
  const auto b = stemcut::testing::WriteText(dir / "b.csv", h + "x,spot_fine,0.6,2.2,1\n");
  ReadReport report;
  try {
    ReadTrialTables({a, b}, &report);
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              b + ":2:1 (trial_id): duplicate trial_id 'x' (first at " + a + ":2)");
  }
}

TEST(PaperTables, AllThreeRead) {
  ReadReport report;
  const TrialSet set =
      ReadTrialTables({stemcut::testing::SourcePath("data/paper/table1_lateral_speed.csv"),
                       stemcut::testing::SourcePath("data/paper/table2_spot_coarse.csv"),
                       stemcut::testing::SourcePath("data/paper/table3_spot_fine.csv")},
                      &report);
  EXPECT_TRUE(report.warnings.empty());
  EXPECT_EQ(set.summaries.size(), 10u + 7u + 6u);
  for (const SummaryRow& s : set.summaries) EXPECT_EQ(s.n, 10);
}

}  // namespace
}  // namespace stemcut

namespace stemcut {
namespace {

TEST(TrialTable, MixedTablesSplitByTrialId) {
  const TrialSet set = Read(
      "trial_id,experiment,spot_diameter_mm,n,stem_diameter_mm,pierce_time_s\n"
      "a1,spot_fine,0.5,,2.2,1.1\n"
      "a2,spot_fine,0.5,1,2.3,1.2\n"
      ",spot_coarse,0.71,10,2.3,0.96\n");
  EXPECT_EQ(set.trials.size(), 2u);
  ASSERT_EQ(set.summaries.size(), 1u);
  EXPECT_EQ(set.summaries[0].n, 10);
  EXPECT_EQ(set.summaries[0].where.ToString(), "t.csv:4");
  EXPECT_EQ(ErrorOf("trial_id,experiment,spot_diameter_mm,n,stem_diameter_mm,pierce_time_s\n"
                    "a1,spot_fine,0.5,3,2.2,1.1\n"),
            "t.csv:2:4 (n): a trial row (trial_id set) must leave n empty or 1, got '3'");
}

}  // namespace
}  // namespace stemcut
