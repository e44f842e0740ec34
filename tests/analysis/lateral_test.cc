#include "stemcut/analysis/lateral.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "stemcut/synth/study.h"
#include "stemcut/trials/table_reader.h"
#include "test_util.h"

namespace stemcut {
namespace {

using ::testing::HasSubstr;

TEST(Lateral, PaperTableOneMeansOnly) {
  ReadReport report;
  const TrialSet set = ReadTrialTables(
      {stemcut::testing::SourcePath("data/paper/table1_lateral_speed.csv")}, &report);
  const LateralResult r = AnalyzeLateral(set);
  ASSERT_EQ(r.groups.size(), 2u);
  const LateralGroup& g = r.groups[0];
  EXPECT_EQ(g.spot_diameter_mm, 0.1);
  EXPECT_FALSE(g.per_trial);
  EXPECT_EQ(g.n_points, 9);
  ASSERT_TRUE(g.regression.valid);
  // Hand check of the slope: Σ(x - x̄)(y - ȳ) / Σ(x - x̄)² over the nine published means.
  const double x[] = {10, 20, 32, 40, 50, 59, 69, 78, 96};
  const double y[] = {0.19, 0.20, 0.17, 0.16, 0.19, 0.17, 0.17, 0.17, 0.20};
  double mx = 0, my = 0;
  for (int i = 0; i < 9; ++i) mx += x[i] / 9, my += y[i] / 9;
  double sxy = 0, sxx = 0;
  for (int i = 0; i < 9; ++i) sxy += (x[i] - mx) * (y[i] - my), sxx += (x[i] - mx) * (x[i] - mx);
  EXPECT_NEAR(g.regression.slope, sxy / sxx, 1e-12);
  EXPECT_LT(g.regression.slope_ci95_lo, 0.0);
  EXPECT_GT(g.regression.slope_ci95_hi, 0.0);
  EXPECT_GT(g.regression.p_value, 0.05);
  EXPECT_FALSE(g.anova.valid);
  EXPECT_THAT(g.verdict, HasSubstr("no significant linear effect at alpha = 0.05"));
  EXPECT_THAT(g.verdict, HasSubstr("needs the per-trial values"));
  EXPECT_THAT(r.groups[1].verdict, HasSubstr("only one lateral speed (96 mm/s)"));
  EXPECT_THAT(r.verdict, HasSubstr("spot 0.5 mm cuts 1.6x as fast as spot 0.1 mm"));
}

TEST(Lateral, PerTrialDataGetRegressionAndAnova) {
  // Cut velocity rises clearly with lateral speed: both tests see it.
  std::string text =
      "trial_id,experiment,spot_diameter_mm,lateral_speed_mm_s,stem_diameter_mm,cut_time_s\n";
  int id = 0;
  for (int speed : {10, 50, 90}) {
    for (double jitter : {-0.2, 0.0, 0.2}) {
      // v_c = 2.0 / t_c; t_c chosen so v_c ≈ 0.1 + 0.004 · speed ± noise.
      const double vc = 0.1 + 0.004 * speed + 0.01 * jitter;
      text += "t" + std::to_string(++id) + ",lateral_speed,0.5," + std::to_string(speed) + ",2.0," +
              std::to_string(2.0 / vc) + "\n";
    }
  }
  TrialSet set;
  ReadReport report;
  AppendTable(ParseCsv(text, "t.csv"), &set, &report);
  const LateralResult r = AnalyzeLateral(set);
  ASSERT_EQ(r.groups.size(), 1u);
  const LateralGroup& g = r.groups[0];
  EXPECT_TRUE(g.per_trial);
  EXPECT_EQ(g.n_points, 9);
  EXPECT_EQ(g.n_speeds, 3);
  EXPECT_NEAR(g.regression.slope, 0.004, 1e-5);
  EXPECT_LT(g.regression.p_value, 1e-6);
  ASSERT_TRUE(g.anova.valid) << g.anova.reason;
  EXPECT_EQ(g.anova.df_between, 2.0);
  EXPECT_EQ(g.anova.df_within, 6.0);
  EXPECT_LT(g.anova.p_value, 1e-6);
  EXPECT_THAT(g.verdict, HasSubstr("a significant linear effect"));
  EXPECT_THAT(g.verdict, HasSubstr("speeds differ"));
}

TEST(Lateral, SyntheticStudyWithoutASpeedEffect) {
  synth::StudyOptions o;
  o.experiment = Experiment::kLateralSpeed;
  o.spot_diameters_mm = {0.1};
  o.lateral_speeds_mm_s = {10, 20, 32, 40, 50, 59, 69, 78, 96};
  o.seed = 7;
  const auto truth = synth::ParseTrueCurve("lognormal:c_star_mm2_s=1.6,d_star_mm=0.85,s=0.7");
  TrialSet set;
  set.trials = synth::GenerateStudy(truth, o);
  const LateralResult r = AnalyzeLateral(set);
  ASSERT_EQ(r.groups.size(), 1u);
  EXPECT_EQ(r.groups[0].n_points, 90);
  ASSERT_TRUE(r.groups[0].anova.valid);
  EXPECT_EQ(r.groups[0].anova.df_between, 8.0);
  EXPECT_EQ(r.groups[0].anova.df_within, 81.0);
  // The generator has no speed effect; the slope's CI covers 0 for this seed.
  EXPECT_LT(r.groups[0].regression.slope_ci95_lo, 0.0);
  EXPECT_GT(r.groups[0].regression.slope_ci95_hi, 0.0);
}

TEST(Lateral, OptionsValidate) {
  std::string error;
  EXPECT_TRUE(LateralOptions{}.Validate(&error));
  EXPECT_FALSE(LateralOptions{1.5}.Validate(&error));
  EXPECT_EQ(error, "alpha must be in (0, 1), got 1.5");
}

}  // namespace
}  // namespace stemcut
