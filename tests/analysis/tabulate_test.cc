#include "stemcut/analysis/tabulate.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "stemcut/analysis/render.h"
#include "stemcut/trials/table_reader.h"
#include "test_util.h"

namespace stemcut {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

TrialSet FromText(const std::string& text) {
  TrialSet set;
  ReadReport report;
  AppendTable(ParseCsv(text, "t.csv"), &set, &report);
  return set;
}

TEST(Tabulate, GroupsTrialsAndSummarisesEachQuantity) {
  const TrialSet set = FromText(
      "trial_id,session,experiment,spot_diameter_mm,stem_diameter_mm,pierce_time_s\n"
      "a,s,spot_fine,0.5,2.0,1.0\n"
      "b,s,spot_fine,0.8,2.2,2.0\n"
      "c,s,spot_fine,0.5,2.4,1.0\n"
      "d,s,spot_fine,0.5,2.2,2.0\n");
  const TabulateResult r = Tabulate(set);
  ASSERT_EQ(r.rows.size(), 2u);
  const TabulateRow& g = r.rows[0];  // first appearance: 0.5 mm
  EXPECT_EQ(g.spot_diameter_mm, 0.5);
  EXPECT_EQ(g.n, 3);
  EXPECT_FALSE(g.published);
  // v_p per trial: 2.0, 2.4, 1.1 → mean 1.833333, sd = √(((1/6)²+(17/30)²+(11/15)²)/2).
  const auto& vp = *g.stats[Index(Quantity::kPierceVelocity)];
  EXPECT_NEAR(vp.mean, 5.5 / 3.0, 1e-12);
  const double sd = std::sqrt(
      (std::pow(2.0 - 5.5 / 3, 2) + std::pow(2.4 - 5.5 / 3, 2) + std::pow(1.1 - 5.5 / 3, 2)) / 2.0);
  EXPECT_NEAR(*vp.sd, sd, 1e-12);
  // t(0.975, 2) = 4.302652730.
  EXPECT_NEAR(*vp.ci95_hi - vp.mean, 4.302652730 * sd / std::sqrt(3.0), 1e-8);
  // C_p = v_p · 0.5 per trial; its mean is half the mean v_p.
  EXPECT_NEAR(g.stats[Index(Quantity::kPierceConstant)]->mean, 5.5 / 6.0, 1e-12);
  EXPECT_FALSE(g.stats[Index(Quantity::kCutTime)]);
  EXPECT_EQ(r.rows[1].n, 1);
  EXPECT_FALSE(r.rows[1].stats[Index(Quantity::kPierceTime)]->sd);
  EXPECT_EQ(r.per_trial.size(), 4u);
  EXPECT_TRUE(r.flags.empty());
}

TEST(Tabulate, RecomputesPublishedRowsWithinTheirRounding) {
  const TrialSet set = FromText(
      "session,experiment,spot_diameter_mm,n,stem_diameter_mm,pierce_time_s,pierce_velocity_mm_s,"
      "pierce_constant_mm2_s\n"
      "p,spot_coarse,3.79,10,2.3,32.0,0.07,0.26\n"
      "p,spot_coarse,0.71,10,2.3,0.96,2.42,1.72\n");
  const TabulateResult r = Tabulate(set);
  ASSERT_EQ(r.rows.size(), 2u);
  const auto& cp = *r.rows[0].recomputed[Index(Quantity::kPierceConstant)];
  // 3.79 · 2.3 / 32.0, over [2.25, 2.35] / [31.95, 32.05].
  EXPECT_NEAR(cp.value, 3.79 * 2.3 / 32.0, 1e-12);
  EXPECT_NEAR(cp.lo, 3.79 * 2.25 / 32.05, 1e-12);
  EXPECT_NEAR(cp.hi, 3.79 * 2.35 / 31.95, 1e-12);
  EXPECT_FALSE(*cp.agrees) << "0.26 ± 0.005 lies below [0.2661, 0.2788]";
  EXPECT_TRUE(*r.rows[0].recomputed[Index(Quantity::kPierceVelocity)]->agrees);
  // 0.71 row: 2.3 / 0.96 = 2.396 vs published 2.42: inside [2.25/0.965, 2.35/0.955].
  EXPECT_TRUE(*r.rows[1].recomputed[Index(Quantity::kPierceVelocity)]->agrees);
  EXPECT_TRUE(*r.rows[1].recomputed[Index(Quantity::kPierceConstant)]->agrees);
  ASSERT_EQ(r.flags.size(), 1u);
  EXPECT_THAT(r.flags[0], HasSubstr("t.csv:2: published pierce_constant_mm2_s = 0.26"));
}

TEST(Tabulate, PaperTableTwoReproducesPublishedVelocitiesAndFlagsOneConstant) {
  ReadReport report;
  const TrialSet set =
      ReadTrialTables({stemcut::testing::SourcePath("data/paper/table2_spot_coarse.csv")}, &report);
  const TabulateResult r = Tabulate(set);
  ASSERT_EQ(r.rows.size(), 7u);
  int constant_disagreements = 0;
  for (const TabulateRow& row : r.rows) {
    EXPECT_TRUE(*row.recomputed[Index(Quantity::kPierceVelocity)]->agrees) << row.spot_diameter_mm;
    if (!*row.recomputed[Index(Quantity::kPierceConstant)]->agrees) {
      ++constant_disagreements;
      EXPECT_EQ(row.spot_diameter_mm, 3.79);
    }
  }
  EXPECT_EQ(constant_disagreements, 1);
  const auto json = TabulateJson(r, false);
  EXPECT_EQ(json["schema"], "stemcut.tabulate/1");
  ASSERT_EQ(json["rows"].size(), 7u);
  const auto& row = json["rows"][5];
  EXPECT_EQ(row["spot_diameter_mm"], 0.71);
  EXPECT_EQ(row["n"], 10);
  EXPECT_EQ(row["pierce_constant_mm2_s"], 1.72);
  EXPECT_EQ(row["pierce_constant_mm2_s_agrees"], true);
  EXPECT_TRUE(row["pierce_constant_mm2_s_sd"].is_null());
  EXPECT_EQ(row["experiment"], "spot_coarse");
}

TEST(Tabulate, MarkdownLooksLikeThePaper) {
  ReadReport report;
  const TrialSet set =
      ReadTrialTables({stemcut::testing::SourcePath("data/paper/table3_spot_fine.csv")}, &report);
  const std::string md = TabulateMarkdown(Tabulate(set));
  EXPECT_THAT(md, HasSubstr("### spot_fine — session paper_fine (published means)"));
  EXPECT_THAT(md, HasSubstr("| spot_diameter_mm | n | stem_diameter_mm | pierce_time_s | "
                            "pierce_velocity_mm_s | pierce_constant_mm2_s | check |"));
  EXPECT_THAT(md, HasSubstr("| 0.8 | 10 | 2.1 | 1.50 | 1.4 | 1.14 | agrees |"));
  EXPECT_THAT(md, Not(HasSubstr("### Trials"))) << "per-trial rows only when asked for";
}

// tabulate --per-trial's CSV: the settings, then the trials, one header; read
// back it is the same trials, so it tabulates to the same summary.
TEST(Tabulate, PerTrialCsvAddsTheTrialsAndReadsBackAsThem) {
  ReadReport report;
  const std::string input = stemcut::testing::SourcePath("fits/synthetic/tables/pierce.csv");
  const TrialSet set = ReadTrialTables({input}, &report);
  const TabulateResult result = Tabulate(set);
  const std::string summary = ToCsv(TabulateTable(result));
  const std::string both = ToCsv(SummaryAndTrialsTable(result));
  EXPECT_EQ(both.rfind("level,trial_id,session,experiment,spot_diameter_mm,", 0), 0u)
      << both.substr(0, 80);
  size_t settings = 0, trials = 0;
  for (size_t at = both.find('\n'); at != std::string::npos && at + 1 < both.size();
       at = both.find('\n', at + 1)) {
    settings += both.compare(at + 1, 8, "setting,") == 0;
    trials += both.compare(at + 1, 6, "trial,") == 0;
  }
  EXPECT_EQ(settings, result.rows.size());
  EXPECT_EQ(trials, set.trials.size());
  const std::string written =
      (stemcut::testing::ScratchDir("tabulate_level") / "both.csv").string();
  stemcut::testing::WriteText(written, both);
  ReadReport again_report;
  const TrialSet again = ReadTrialTables({written}, &again_report);
  EXPECT_TRUE(again_report.warnings.empty()) << again_report.warnings.front();
  ASSERT_EQ(again.trials.size(), set.trials.size());
  EXPECT_TRUE(again.summaries.empty()) << "setting rows are skipped, not read as summaries";
  EXPECT_EQ(ToCsv(TabulateTable(Tabulate(again))), summary);
  // Any other level is an error at its cell.
  std::string bad = both;
  bad.replace(bad.find("\ntrial,") + 1, 5, "trail");
  stemcut::testing::WriteText(written, bad);
  EXPECT_THAT(
      stemcut::testing::InputErrorMessage([&] { ReadTrialTables({written}, &again_report); }),
      HasSubstr(":11:1 (level): expected 'trial' or 'setting', got 'trail'"));
}

TEST(Tabulate, MarkdownPerTrialAddsTheTrialsAfterTheSummary) {
  ReadReport report;
  const TrialSet set = ReadTrialTables(
      {stemcut::testing::SourcePath("fits/synthetic/tables/pierce.csv")}, &report);  // joined
  const TabulateResult result = Tabulate(set);
  const std::string summary = TabulateMarkdown(result);
  const std::string md = TabulateMarkdown(result, true);
  ASSERT_EQ(md.rfind(summary, 0), 0u) << "the summary comes first, unchanged";
  const std::string trials = md.substr(summary.size());
  EXPECT_THAT(trials, HasSubstr("### Trials"));
  // A pierce table: no cut or lateral-speed columns, which no trial fills.
  EXPECT_THAT(trials,
              HasSubstr("| trial_id | session | experiment | spot_diameter_mm | stem_diameter_mm | "
                        "pierce_time_s | pierce_velocity_mm_s | pierce_constant_mm2_s |"));
  EXPECT_THAT(trials, Not(HasSubstr("cut_time_s")));
  // p0001: stem 2.15 mm pierced in 1.047 s by a 0.4 mm spot, so
  // v_p = 2.15 / 1.047 = 2.053 mm/s and C_p = 2.053 × 0.4 = 0.8214 mm²/s.
  EXPECT_THAT(
      trials,
      HasSubstr("| p0001 | synthetic | spot_coarse | 0.4 | 2.15 | 1.047 | 2.053 | 0.8214 |"));
  size_t lines =
      0;  // of the table starting "| ": its header, then one per trial (the rule is "|---")
  for (size_t at = trials.find("\n| "); at != std::string::npos; at = trials.find("\n| ", at + 1))
    ++lines;
  EXPECT_EQ(lines, set.trials.size() + 1) << "one row per trial";
}

}  // namespace
}  // namespace stemcut
