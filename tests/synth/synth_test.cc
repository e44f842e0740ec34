#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "stemcut/analysis/tabulate.h"
#include "stemcut/synth/study.h"
#include "stemcut/trials/table_reader.h"

namespace stemcut::synth {
namespace {

using ::testing::HasSubstr;

const char kTruth[] = "lognormal:c_star_mm2_s=1.6,d_star_mm=0.85,s=0.7";

TEST(SynthStudy, SameSeedSameBytesOtherSeedOtherData) {
  StudyOptions o;
  const TrueCurve truth = ParseTrueCurve(kTruth);
  const std::string a = StudyToCsv(GenerateStudy(truth, o), truth, o);
  const std::string b = StudyToCsv(GenerateStudy(truth, o), truth, o);
  EXPECT_EQ(a, b);
  o.seed = 2;
  EXPECT_NE(a, StudyToCsv(GenerateStudy(truth, o), truth, o));
}

TEST(SynthStudy, FollowsTheTruthAndTheDefinitions) {
  StudyOptions o;
  o.spot_diameters_mm = {0.3, 0.85, 2.0};
  o.trials_per_setting = 200;
  o.timing_noise = 0.05;
  const TrueCurve truth = ParseTrueCurve(kTruth);
  TrialSet set;
  set.trials = GenerateStudy(truth, o);
  ASSERT_EQ(set.trials.size(), 600u);
  std::set<std::string> ids;
  for (const Trial& t : set.trials) {
    ids.insert(t.trial_id);
    EXPECT_GE(t.stem_diameter_mm, 2.1);
    EXPECT_LE(t.stem_diameter_mm, 2.4);
    EXPECT_TRUE(t.pierce_time_s);
    EXPECT_FALSE(t.cut_time_s);
  }
  EXPECT_EQ(ids.size(), 600u);
  const TabulateResult r = Tabulate(set);
  ASSERT_EQ(r.rows.size(), 3u);
  for (const TabulateRow& row : r.rows) {
    // Median-unbiased noise: mean C_p within 2% of the truth with 200 trials at σ = 0.05.
    const double cp = row.stats[Index(Quantity::kPierceConstant)]->mean;
    EXPECT_NEAR(cp / truth(row.spot_diameter_mm), 1.0, 0.02) << row.spot_diameter_mm;
  }
}

TEST(SynthStudy, CutExperimentsUseTheCutTimeModelAndOneOutlierIsMarked) {
  StudyOptions o;
  o.experiment = Experiment::kHarvest;
  o.spot_diameters_mm = {0.9};
  o.timing_noise = 0.0;
  o.cut_k = 2.0;
  o.outlier = true;
  const TrueCurve truth = ParseTrueCurve(kTruth);
  const auto trials = GenerateStudy(truth, o);
  int outliers = 0;
  for (const Trial& t : trials) {
    const double expected = 2.0 * M_PI * t.stem_diameter_mm * t.stem_diameter_mm / 4.0 / truth(0.9);
    if (!t.notes.empty()) {
      ++outliers;
      EXPECT_NEAR(*t.cut_time_s, 3.0 * expected, 0.003);
    } else {
      EXPECT_NEAR(*t.cut_time_s, expected, 0.0006);
    }
  }
  EXPECT_EQ(outliers, 1);
}

TEST(SynthStudy, CsvReadsBackAsAValidTrialTable) {
  StudyOptions o;
  o.experiment = Experiment::kLateralSpeed;
  o.lateral_speeds_mm_s = {10, 50};
  o.spot_diameters_mm = {0.1, 0.5};
  const TrueCurve truth = ParseTrueCurve(kTruth);
  const auto trials = GenerateStudy(truth, o);
  const std::string csv = StudyToCsv(trials, truth, o);
  TrialSet set;
  ReadReport report;
  AppendTable(ParseCsv(csv, "synth.csv"), &set, &report);
  EXPECT_TRUE(report.warnings.empty());
  ASSERT_EQ(set.trials.size(), 40u);
  EXPECT_EQ(set.trials[0].cut_time_s, trials[0].cut_time_s);
  EXPECT_THAT(csv, HasSubstr("# truth: lognormal(c_star_mm2_s=1.6, d_star_mm=0.85, s=0.7)"));
}

TEST(SynthStudy, BadCurveAndOptionsAreRejected) {
  EXPECT_THROW(ParseTrueCurve("cubic:a=1"), InputError);
  EXPECT_THROW(ParseTrueCurve("lognormal"), InputError);
  EXPECT_THROW(ParseTrueCurve("lognormal:c_star_mm2_s=1,d_star_mm=1"), InputError);
  EXPECT_THROW(ParseTrueCurve("lognormal:c_star_mm2_s=1,d_star_mm=-1,s=1"), InputError);
  EXPECT_THROW(ParseTrueCurve("lognormal:c_star_mm2_s=1,d_star_mm=1,s=1,q=2"), InputError);
  StudyOptions o;
  std::string error;
  EXPECT_TRUE(o.Validate(&error));
  o.spot_diameters_mm = {0.5, -1};
  EXPECT_FALSE(o.Validate(&error));
  EXPECT_EQ(error, "spot_diameters_mm: -1 is not > 0");
  o = StudyOptions{};
  o.experiment = Experiment::kLateralSpeed;
  EXPECT_FALSE(o.Validate(&error));
}

}  // namespace
}  // namespace stemcut::synth
