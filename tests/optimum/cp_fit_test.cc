#include "stemcut/optimum/cp_fit.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "stemcut/optimum/cp_report.h"
#include "stemcut/synth/study.h"
#include "stemcut/trials/table_reader.h"
#include "test_util.h"

namespace stemcut::optimum {
namespace {

using ::testing::HasSubstr;

TrialSet Synthetic(uint64_t seed, double noise, const std::string& session = "synth",
                   const std::string& curve = "lognormal:c_star_mm2_s=1.6,d_star_mm=0.85,s=0.7",
                   const std::string& prefix = "T") {
  synth::StudyOptions o;
  o.spot_diameters_mm = {0.3, 0.5, 0.7, 0.9, 1.2, 1.6, 2.2};
  o.timing_noise = noise;
  o.seed = seed;
  o.session = session;
  o.trial_id_prefix = prefix;
  TrialSet set;
  set.trials = synth::GenerateStudy(synth::ParseTrueCurve(curve), o);
  return set;
}

CpFitOptions Options(const std::string& model) {
  CpFitOptions o;
  o.model = model;
  return o;
}

TEST(CpFit, RecoversTheTruthFromNearlyNoiselessTrials) {
  const CpData data = CollectCpData(Synthetic(1, 0.001));
  EXPECT_EQ(data.kind, DataKind::kTrials);
  EXPECT_EQ(data.points.size(), 70u);
  const CpFitResult r = FitCp(data, Options("lognormal"));
  // The model asked for, then the two reference models without an optimum.
  ASSERT_EQ(r.models.size(), 3u);
  EXPECT_EQ(r.models[1].name, "constant");
  EXPECT_EQ(r.models[2].name, "power");
  const ModelFit& m = r.models[0];
  ASSERT_TRUE(m.fit.usable) << m.fit.problem;
  EXPECT_NEAR(m.d_star.value, 0.85, 0.005);
  EXPECT_NEAR(m.c_star.value, 1.6, 0.005);
  EXPECT_NEAR(m.fit.Value("s"), 0.7, 0.005);
  EXPECT_EQ(r.best, "lognormal");
}

TEST(CpFit, AutoRanksEveryModelByAiccAndPrefersTheTrueOne) {
  const CpFitResult r = FitCp(CollectCpData(Synthetic(3, 0.05)), Options("auto"));
  ASSERT_EQ(r.models.size(), 6u);
  EXPECT_EQ(r.best, "lognormal");
  EXPECT_THAT(r.rule, HasSubstr("ranked by AICc"));
  double weights = 0.0;
  for (const ModelFit& m : r.models) {
    ASSERT_TRUE(m.fit.usable) << m.name << ": " << m.fit.problem;
    EXPECT_GE(m.rank, 1);
    weights += *m.akaike_weight;
    if (m.rank == 1) {
      EXPECT_EQ(*m.delta_aicc, 0.0);
    }
  }
  EXPECT_NEAR(weights, 1.0, 1e-12);
}

// The fitted optimum of the paper's Table II against an independent brute-force
// search: for fixed (D*, s) the best C* of the lognormal is linear least
// squares, C* = Σ y f / Σ f², so a fine grid over (D*, s) finds the optimum.
TEST(CpFit, PaperTableTwoLognormalMatchesABruteForceSearch) {
  ReadReport report;
  const TrialSet set =
      ReadTrialTables({stemcut::testing::SourcePath("data/paper/table2_spot_coarse.csv")}, &report);
  const CpData data = CollectCpData(set);
  const CpFitResult r = FitCp(data, Options("lognormal"));
  const ModelFit& m = r.models[0];
  ASSERT_TRUE(m.fit.usable) << m.fit.problem;
  double best_rss = kInfinity, best_d = 0, best_s = 0;
  for (double d = 0.3; d <= 1.2; d += 0.0005) {
    for (double s = 0.5; s <= 1.6; s += 0.0005) {
      double sfy = 0, sff = 0;
      for (const auto& p : data.points) {
        const double u = std::log(p.spot_diameter_mm / d);
        const double f = std::exp(-u * u / (2 * s * s));
        sfy += f * p.pierce_constant_mm2_s;
        sff += f * f;
      }
      const double c = sfy / sff;
      double rss = 0;
      for (const auto& p : data.points) {
        const double u = std::log(p.spot_diameter_mm / d);
        const double e = p.pierce_constant_mm2_s - c * std::exp(-u * u / (2 * s * s));
        rss += e * e;
      }
      if (rss < best_rss) best_rss = rss, best_d = d, best_s = s;
    }
  }
  EXPECT_LE(m.fit.chi2, best_rss * (1 + 1e-9));
  EXPECT_NEAR(m.d_star.value, best_d, 0.002);
  EXPECT_NEAR(m.fit.Value("s"), best_s, 0.002);
  // The profile interval contains the estimate and is asymmetric in general.
  EXPECT_LT(*m.d_star.ci95_profile.lo, m.d_star.value);
  EXPECT_GT(*m.d_star.ci95_profile.hi, m.d_star.value);
}

TEST(CpFit, JointFitSharesTheShapeAndEstimatesEachSessionsLevel) {
  TrialSet set =
      Synthetic(11, 0.08, "warm", "lognormal:c_star_mm2_s=1.6,d_star_mm=0.85,s=0.7", "A");
  const TrialSet cold =
      Synthetic(12, 0.08, "cold", "lognormal:c_star_mm2_s=1.2,d_star_mm=0.85,s=0.7", "B");
  set.trials.insert(set.trials.end(), cold.trials.begin(), cold.trials.end());
  const CpData data = CollectCpData(set);
  ASSERT_EQ(data.sessions.size(), 2u);
  CpFitOptions o = Options("lognormal");
  o.joint = true;
  const CpFitResult r = FitCp(data, o);
  const ModelFit& m = r.models[0];
  ASSERT_TRUE(m.fit.usable) << m.fit.problem;
  EXPECT_EQ(m.fit.p, 4);
  ASSERT_EQ(m.sessions.size(), 2u);
  EXPECT_EQ(m.sessions[1].session, "cold");
  EXPECT_NEAR(m.sessions[1].factor, 0.75, 0.05);
  EXPECT_GT(*m.sessions[1].factor_se, 0.0);
  EXPECT_NEAR(m.d_star.value, 0.85, 0.05);
  EXPECT_EQ(m.fit.params[1].name, "c_star_mm2_s[cold]");
  // Without --joint the data are pooled and a warning says so.
  const CpFitResult pooled = FitCp(data, Options("lognormal"));
  EXPECT_EQ(pooled.models[0].fit.p, 3);
  ASSERT_FALSE(pooled.warnings.empty());
  EXPECT_THAT(pooled.warnings[0], HasSubstr("--joint"));
}

TEST(CpFit, RobustLossListsTheOutlyingTrial) {
  synth::StudyOptions o;
  o.spot_diameters_mm = {0.3, 0.5, 0.7, 0.9, 1.2, 1.6, 2.2};
  o.timing_noise = 0.03;
  o.outlier = true;
  o.outlier_factor = 0.25;  // a pierce 4× too fast: C_p 4× too high
  o.seed = 5;
  TrialSet set;
  set.trials = synth::GenerateStudy(
      synth::ParseTrueCurve("lognormal:c_star_mm2_s=1.6,d_star_mm=0.85,s=0.7"), o);
  std::string outlier_id;
  for (const Trial& t : set.trials) {
    if (!t.notes.empty()) outlier_id = t.trial_id;
  }
  CpFitOptions fit = Options("lognormal");
  fit.loss = fit::LossType::kCauchy;
  const CpFitResult r = FitCp(CollectCpData(set), fit);
  const ModelFit& m = r.models[0];
  ASSERT_TRUE(m.fit.usable) << m.fit.problem;
  ASSERT_EQ(m.outliers.size(), 1u);
  EXPECT_EQ(m.outliers[0].label, outlier_id);
  EXPECT_GT(m.loss_scale, 0.0);
  EXPECT_NEAR(m.d_star.value, 0.85, 0.03);
}

// Options the fit could not use as given are listed with their Given and
// Used values in the text and the JSON, and each is a warning; a fit that
// used its options as given lists none.
TEST(CpFit, ChangedSettingsAreGivenUsedAndWarned) {
  const CpData data = CollectCpData(Synthetic(3, 0.02));
  CpFitOptions asked = Options("lognormal");
  asked.bootstrap = 0;
  const CpFitResult plain = FitCp(data, asked);
  EXPECT_TRUE(plain.changed_settings.empty());
  EXPECT_THAT(FitText(plain), ::testing::Not(HasSubstr("Settings changed")));
  EXPECT_EQ(FitJson(plain, asked, {})["settings_changed"], nlohmann::json::array());

  asked.joint = true;  // one session: one curve
  asked.loss = fit::LossType::kHuber;
  const CpFitResult changed = FitCp(data, asked);
  ASSERT_EQ(changed.changed_settings.size(), 2u);
  EXPECT_EQ(changed.changed_settings[0].setting, "joint");
  EXPECT_EQ(changed.changed_settings[1].setting, "sandwich");
  EXPECT_FALSE(changed.models[0].joint);
  EXPECT_TRUE(changed.models[0].fit.sandwich);
  const nlohmann::json j = FitJson(changed, asked, {});
  EXPECT_EQ(j["settings_changed"][1],
            (nlohmann::json{{"setting", "sandwich"},
                            {"given", "false"},
                            {"used", "true"},
                            {"why", "a robust loss's covariance is the M-estimator sandwich"}}));
  EXPECT_THAT(FitText(changed),
              HasSubstr("Settings changed:\n    setting   Given  Used   why\n"
                        "    joint     true   false  the data hold one session\n"));
  EXPECT_THAT(changed.warnings, ::testing::Contains(HasSubstr("sandwich: given false, used true")));
}

TEST(CpFit, BadDataGiveUnusableFitsWithReasons) {
  std::string text = "trial_id,experiment,spot_diameter_mm,stem_diameter_mm,pierce_time_s\n";
  for (int i = 0; i < 6; ++i)
    text += "t" + std::to_string(i) + ",spot_fine,0.9,2.2," + std::to_string(1.4 + 0.01 * i) + "\n";
  TrialSet set;
  ReadReport report;
  AppendTable(ParseCsv(text, "one.csv"), &set, &report);
  const CpFitResult r = FitCp(CollectCpData(set), Options("auto"));
  EXPECT_EQ(r.best, "");
  EXPECT_THAT(r.no_optimum_reason, HasSubstr("no model with an optimum could be fitted (lognormal: "
                                             "lognormal needs at least 3 distinct spot diameters"));
  for (const ModelFit& m : r.models) {
    if (m.name == "constant") {
      EXPECT_TRUE(m.fit.usable);  // one spot diameter is all a constant needs
      continue;
    }
    EXPECT_FALSE(m.fit.usable);
    EXPECT_THAT(m.fit.problem, HasSubstr("distinct spot diameters, the data have 1"));
  }

  std::string few =
      "trial_id,experiment,spot_diameter_mm,stem_diameter_mm,pierce_time_s\n"
      "a,spot_fine,0.5,2.2,1.2\nb,spot_fine,0.9,2.2,1.4\nc,spot_fine,1.3,2.2,2.0\n";
  TrialSet three;
  AppendTable(ParseCsv(few, "few.csv"), &three, &report);
  const CpFitResult f = FitCp(CollectCpData(three), Options("lognormal"));
  EXPECT_FALSE(f.models[0].fit.usable);
  EXPECT_THAT(f.models[0].fit.problem, HasSubstr("too few points: 3 for 3 parameters"));

  EXPECT_THROW(CollectCpData(TrialSet{}), InputError);
  CpFitOptions bad;
  bad.model = "cubic";
  std::string error;
  EXPECT_FALSE(bad.Validate(&error));
  EXPECT_THAT(error, HasSubstr("unknown model 'cubic'"));
}

TEST(CpFit, SummaryRowsWithSdUseAParametricBootstrap) {
  const std::string text =
      "session,experiment,spot_diameter_mm,n,stem_diameter_mm,pierce_constant_mm2_s,pierce_"
      "constant_mm2_s_sd\n"
      "s,spot_fine,0.3,10,2.2,0.70,0.10\ns,spot_fine,0.5,10,2.2,1.20,0.12\n"
      "s,spot_fine,0.7,10,2.2,1.52,0.15\ns,spot_fine,0.9,10,2.2,1.58,0.15\n"
      "s,spot_fine,1.2,10,2.2,1.40,0.14\ns,spot_fine,1.6,10,2.2,1.05,0.10\n"
      "s,spot_fine,2.2,10,2.2,0.60,0.08\n";
  TrialSet set;
  ReadReport report;
  AppendTable(ParseCsv(text, "sd.csv"), &set, &report);
  const CpData data = CollectCpData(set);
  EXPECT_TRUE(data.sigma_known);
  EXPECT_NEAR(data.points[0].sigma.value(), 0.10 / std::sqrt(10.0), 1e-12);
  CpFitOptions o = Options("lognormal");
  o.bootstrap = 300;
  o.seed = 9;
  const CpFitResult r = FitCp(data, o);
  const ModelFit& m = r.models[0];
  ASSERT_TRUE(m.fit.usable) << m.fit.problem;
  EXPECT_TRUE(m.fit.sigma_known);
  EXPECT_EQ(m.bootstrap.method, BootstrapMethod::kParametric);
  EXPECT_EQ(m.bootstrap.requested, 300);
  EXPECT_EQ(static_cast<int>(m.bootstrap_params.size()) + m.bootstrap.failed, 300);
  ASSERT_TRUE(m.d_star.ci95_bootstrap.lo && m.d_star.ci95_bootstrap.hi);
  EXPECT_LT(*m.d_star.ci95_bootstrap.lo, m.d_star.value);
  EXPECT_GT(*m.d_star.ci95_bootstrap.hi, m.d_star.value);
  // Same seed, same intervals.
  const CpFitResult again = FitCp(data, o);
  EXPECT_EQ(*again.models[0].d_star.ci95_bootstrap.lo, *m.d_star.ci95_bootstrap.lo);
}

TEST(CpFit, JsonFollowsTheSchema) {
  CpFitOptions o = Options("auto");
  o.bootstrap = 50;
  const CpFitResult r = FitCp(CollectCpData(Synthetic(2, 0.1)), o);
  const auto j = FitJson(r, o, {"study.csv"});
  EXPECT_EQ(j["schema"], "stemcut.fit/1");
  EXPECT_EQ(j["best"], r.best);
  ASSERT_EQ(j["models"].size(), 6u);
  const auto& m = j["models"][0];
  for (const char* key : {"name", "aicc", "bic", "params", "optimum", "correlation", "bootstrap"}) {
    EXPECT_TRUE(m.contains(key)) << key;
  }
  EXPECT_TRUE(m["params"]["d_star_mm"]["value"].is_number());
  EXPECT_TRUE(m["params"]["d_star_mm"]["stderr"].is_number());
  const auto& dstar = m["optimum"]["spot_diameter_mm"];
  EXPECT_TRUE(dstar["value"].is_number());
  EXPECT_EQ(dstar["ci95"].size(), 2u);
  EXPECT_EQ(dstar["ci95_bootstrap"].size(), 2u);
  EXPECT_EQ(dstar["ci95_profile"].size(), 2u);
  EXPECT_TRUE(m["optimum"]["pierce_constant_mm2_s"]["ci95"][0].is_number());
  EXPECT_EQ(m["bootstrap"]["method"], "cases");
  EXPECT_THAT(FitText(r), HasSubstr("Best: " + r.best));
}

}  // namespace
}  // namespace stemcut::optimum
