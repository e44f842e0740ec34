// An optimum only where the data show one. Studies are drawn here from known
// curves C_p(D) with multiplicative timing noise, by a generator of this file
// (not synth::GenerateStudy): flat and monotone curves have no optimum, so any
// reported D* is wrong whatever the fit says about it; a saturated design
// cannot tell the shapes apart. Intervals of positive quantities must stay
// positive, and a robust loss must not inflate the errors by the outliers it
// discounts.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <regex>

#include "optimum/draw.h"
#include "stemcut/core/csv.h"
#include "stemcut/core/data_checks.h"
#include "stemcut/core/error.h"
#include "stemcut/optimum/cp_fit.h"
#include "stemcut/optimum/cp_report.h"
#include "stemcut/optimum/plan.h"
#include "stemcut/trials/table_reader.h"

namespace stemcut::optimum {
namespace {

using ::testing::HasSubstr;

TEST(HonestOptimum, APeakInsideTheRangeIsFound) {
  int found = 0;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const CpFitResult r = FitAuto(Draw(
        [](double d) { return 1.6 * std::exp(-std::pow(std::log(d / 0.85), 2) / (2 * 0.5 * 0.5)); },
        kSpots, 6, 0.12, 200 + seed));
    ExpectPositiveIntervals(r);
    if (r.best.empty()) continue;
    ++found;
    EXPECT_NEAR(r.Best()->d_star.value, 0.85, 0.2);
  }
  EXPECT_GE(found, 19);
}

// The quoted D*: with one model fitted it is that model's log-scale interval
// (widened only by the sandwich error, the profile being off); with several,
// it holds every well-weighted model's own interval; with no optimum there is
// nothing to quote, and the JSON says null.
TEST(QuotedOptimum, OneModelIsItsOwnIntervalAndSeveralAreAllHeld) {
  const auto curve = [](double d) {
    return 1.6 * std::exp(-std::pow(std::log(d / 0.85), 2) / (2 * 0.5 * 0.5));
  };
  const CpData data = CollectCpData(Draw(curve, kSpots, 6, 0.12, 301));
  CpFitOptions o;
  o.model = "lognormal";
  o.profile = false;
  const CpFitResult one = FitCp(data, o);
  ASSERT_FALSE(one.best.empty());
  const Estimate& d = one.Best()->d_star;
  ASSERT_TRUE(one.quoted.d_star_mm && d.standard_error && d.sandwich_standard_error);
  EXPECT_NEAR(*one.quoted.d_star_mm, d.value, 1e-12 * d.value);
  const double se = std::max(*d.standard_error, *d.sandwich_standard_error);
  EXPECT_NEAR(*one.quoted.log_standard_error, se / d.value, 1e-12);
  // Symmetric in ln D* about the estimate, by the quantile t:
  const double t = std::log(*one.quoted.ci95.hi / d.value) / *one.quoted.log_standard_error;
  EXPECT_NEAR(std::log(d.value / *one.quoted.ci95.lo) / *one.quoted.log_standard_error, t, 1e-9);
  EXPECT_GT(t, 1.96);
  EXPECT_LT(t, 2.05);  // Student's t at 42 degrees of freedom, not a wider factor
  EXPECT_LE(*one.quoted.ci95.lo, *d.ci95.lo * (1 + 1e-12));
  EXPECT_GE(*one.quoted.ci95.hi, *d.ci95.hi * (1 - 1e-12));
  EXPECT_THAT(one.quoted.why, HasSubstr("the one peaked model fitted"));

  o.model = "auto";
  const CpFitResult all = FitCp(data, o);
  ASSERT_TRUE(all.quoted.d_star_mm);
  double weight = 0.0;
  for (const auto& [name, w] : all.quoted.weights) weight += w;
  EXPECT_NEAR(weight, 1.0, 1e-12);
  for (const ModelFit& m : all.models) {
    const auto it = std::find_if(all.quoted.weights.begin(), all.quoted.weights.end(),
                                 [&](const auto& p) { return p.first == m.name; });
    if (it == all.quoted.weights.end() || it->second < 0.05) continue;
    EXPECT_LE(*all.quoted.ci95.lo, *m.d_star.ci95.lo * (1 + 1e-9)) << m.name;
    EXPECT_GE(*all.quoted.ci95.hi, *m.d_star.ci95.hi * (1 - 1e-9)) << m.name;
  }
  EXPECT_LT(*all.quoted.ci95.lo, *all.quoted.d_star_mm);
  EXPECT_GT(*all.quoted.ci95.hi, *all.quoted.d_star_mm);

  const CpFitResult flat = FitAuto(Draw([](double) { return 1.2; }, kSpots, 6, 0.12, 302));
  ASSERT_TRUE(flat.best.empty());
  EXPECT_FALSE(flat.quoted.d_star_mm);
  EXPECT_TRUE(FitJson(flat, CpFitOptions{}, {})["quoted"].is_null());
  EXPECT_DOUBLE_EQ(FitJson(all, o, {})["quoted"]["d_star_mm"].get<double>(), *all.quoted.d_star_mm);
}

// The planner refuses to plan around no optimum, checks its options, and
// writes a template the trial reader takes once the lab fills it in.
TEST(Plan, RefusesWithoutAnOptimumAndWritesATemplateThatReadsBack) {
  PlanOptions p;
  p.trials = 4;
  p.simulations = 5;
  CpFitOptions o;
  o.profile = false;
  const CpData flat = CollectCpData(Draw([](double) { return 1.2; }, kSpots, 6, 0.12, 302));
  try {
    PlanNextTrials(flat, o, p);
    ADD_FAILURE() << "planned around flat data";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no optimum to plan around: "));
  }
  std::string error;
  PlanOptions bad = p;
  bad.trials = 1;
  EXPECT_FALSE(bad.Validate(&error));
  EXPECT_THAT(error, HasSubstr("--trials"));
  bad = p;
  bad.candidate_spots_mm = {0.5, -1.0};
  EXPECT_FALSE(bad.Validate(&error));
  EXPECT_THAT(error, HasSubstr("--spots"));

  const auto curve = [](double d) {
    return 1.6 * std::exp(-std::pow(std::log(d / 0.85), 2) / (2 * 0.5 * 0.5));
  };
  p.candidate_spots_mm = {0.4, 0.9, 1.6};
  const Plan plan = PlanNextTrials(CollectCpData(Draw(curve, kSpots, 4, 0.12, 303)), o, p);
  // 3 singles, 3 pairs, the even spread.
  EXPECT_EQ(plan.designs.size(), 7u);
  std::string csv = PlanTemplateCsv(plan.designs.front(), plan.session);
  int rows = 0;
  std::string filled;
  for (size_t at = 0, next; at < csv.size(); at = next + 1, ++rows) {
    next = csv.find('\n', at);
    std::string line = csv.substr(at, next - at);
    if (rows > 0) line = line.substr(0, line.size() - 1) + "2.2,1.5";  // the lab's stem and time
    filled += line + "\n";
  }
  EXPECT_EQ(rows, 5);  // header + 4 trials
  TrialSet set;
  ReadReport report;
  AppendTable(ParseCsv(filled, "next.csv"), &set, &report);
  ASSERT_EQ(set.trials.size(), 4u);
  EXPECT_EQ(set.trials[0].session, plan.session);
}

TEST(HonestOptimum, SaturatedDesignsSaySo) {
  // Two spot diameters: every two-parameter curve passes through both means.
  const CpFitResult two =
      FitAuto(Draw([](double d) { return 1.6 * d / (0.25 + d * d); }, {0.4, 0.9}, 8, 0.1, 7));
  EXPECT_EQ(two.best, "");
  EXPECT_FALSE(two.no_optimum_reason.empty());
  // Three spot diameters with a three-parameter model asked for alone: the
  // lognormal passes through the three means.
  CpFitOptions o;
  o.model = "lognormal";
  const CpFitResult three = FitCp(
      CollectCpData(Draw([](double d) { return 1.6 * std::exp(-std::pow(std::log(d / 0.8), 2)); },
                         {0.4, 0.8, 1.6}, 8, 0.02, 8)),
      o);
  EXPECT_TRUE(three.models[0].saturated);
  EXPECT_EQ(three.best, "");
  EXPECT_THAT(three.no_optimum_reason, HasSubstr("design cannot tell the shapes apart"));
}

TEST(HonestOptimum, TooFewPointsForAiccAreUnusableWithNullStatistics) {
  // Four points for the three-parameter models: n = p + 1, AICc undefined.
  const CpFitResult r = FitAuto(
      Draw([](double d) { return 1.6 * d / (0.5 + d * d); }, {0.4, 0.7, 1.0, 1.5}, 1, 0.05, 9));
  for (const ModelFit& m : r.models) {
    if (m.fit.p + 1 >= m.fit.n) {
      EXPECT_FALSE(m.fit.usable) << m.name;
      EXPECT_THAT(m.fit.problem, HasSubstr("too few points")) << m.name;
    }
  }
  const auto j = FitJson(r, {}, {});
  for (const auto& m : j["models"]) {
    if (m["usable"].get<bool>()) continue;
    for (const char* key : {"chi2", "aic", "aicc", "bic", "r2"}) {
      EXPECT_TRUE(m[key].is_null()) << m["name"] << " " << key;
    }
  }
  const std::string text = FitText(r);
  // No statistic prints as nan or inf (an unbounded interval says "+inf" or
  // "-inf" on purpose, which this pattern leaves alone).
  EXPECT_FALSE(std::regex_search(text, std::regex("(^|[ =(])(-?nan|inf)\\b"))) << text;
}

TEST(HonestOptimum, RobustLossErrorsFollowTheDiscountedResiduals) {
  auto curve = [](double d) { return 1.6 * std::exp(-std::pow(std::log(d / 0.85), 2) / 0.5); };
  TrialSet clean = Draw(curve, kSpots, 8, 0.08, 11);
  TrialSet dirty = clean;
  dirty.trials[20].pierce_time_s = *dirty.trials[20].pierce_time_s / 10.0;  // C_p 10x too high
  CpFitOptions o;
  o.model = "lognormal";
  o.profile = false;
  const CpFitResult reference = FitCp(CollectCpData(clean), o);
  o.loss = fit::LossType::kCauchy;
  const CpFitResult robust = FitCp(CollectCpData(dirty), o);
  const double se_clean = *reference.models[0].d_star.standard_error;
  const double se_robust = *robust.models[0].d_star.standard_error;
  EXPECT_THAT(robust.models[0].fit.StderrBasis(), HasSubstr("M-estimator sandwich"));
  // The outlier is discounted: its standard error is close to the clean one
  // (the raw chi2 would scale it by about 15).
  EXPECT_LT(se_robust, 1.6 * se_clean) << se_robust << " vs " << se_clean;
  EXPECT_GT(se_robust, 0.6 * se_clean);
  EXPECT_NEAR(robust.models[0].d_star.value, reference.models[0].d_star.value, 3 * se_clean);
}

TEST(DataChecks, AnOutlyingTrialIsFlaggedAndCleanStudiesRarelyAre) {
  auto curve = [](double d) { return 1.6 * std::exp(-std::pow(std::log(d / 0.85), 2) / 0.5); };
  TrialSet set = Draw(curve, kSpots, 5, 0.15, 21);
  set.trials[12].pierce_time_s = *set.trials[12].pierce_time_s / 3.6;  // timed 3.6x too early
  const std::vector<DataFlag> flags = CheckCpData(CollectCpData(set));
  ASSERT_EQ(flags.size(), 1u);
  EXPECT_EQ(flags[0].check, DataCheck::kTrialOutlier);
  EXPECT_EQ(flags[0].item, "t12");
  EXPECT_THAT(flags[0].Text(), HasSubstr("trial_outlier: trial t12: "));
  // The fit reports the flag and keeps the point.
  const CpFitResult r = FitAuto(set);
  ASSERT_EQ(r.flags.size(), 1u);
  EXPECT_EQ(r.data.points.size(), set.trials.size());
  EXPECT_THAT(FitText(r), HasSubstr("Data flags (1; the fit keeps every point)"));
  EXPECT_EQ(FitJson(r, {}, {})["flags"][0]["check"], "trial_outlier");

  // Clean studies, 3 to 10 trials per setting and 5-25% noise: under 0.5% of
  // trials flagged (a normal tail beyond 4 sd is 0.006%; the robust spread
  // of small settings is itself uncertain).
  int flagged = 0, trials = 0;
  for (uint64_t seed = 1; seed <= 120; ++seed) {
    const int per = 3 + static_cast<int>(seed % 8);
    const double noise = 0.05 + 0.2 * static_cast<double>(seed % 5) / 4.0;
    const TrialSet clean = Draw(curve, kSpots, per, noise, 1000 + seed);
    flagged += static_cast<int>(CheckCpData(CollectCpData(clean)).size());
    trials += static_cast<int>(clean.trials.size());
  }
  EXPECT_LT(flagged, 0.005 * trials) << flagged << " of " << trials;
}

// Sessions at their own levels (stems stored differently), the same spots.
TrialSet Sessions(const std::function<double(double)>& curve, const std::vector<double>& levels,
                  int per, double noise, uint64_t seed) {
  TrialSet all;
  for (size_t s = 0; s < levels.size(); ++s) {
    TrialSet one =
        Draw([&](double d) { return levels[s] * curve(d); }, kSpots, per, noise, seed + 7919 * s);
    for (Trial& t : one.trials) {
      t.trial_id = "s" + std::to_string(s) + "-" + t.trial_id;
      t.session = "session" + std::to_string(s);
      all.trials.push_back(t);
    }
  }
  return all;
}

std::vector<DataFlag> Only(const std::vector<DataFlag>& flags, DataCheck check) {
  std::vector<DataFlag> out;
  for (const DataFlag& f : flags) {
    if (f.check == check) out.push_back(f);
  }
  return out;
}

// A whole setting timed twice too long (60 fps clips of one day taken as
// 30 fps): its trials agree with each other, so only the other
// sessions at that spot can show it.
TEST(DataChecks, ASettingThatDepartsFromTheOtherSessionsIsFlagged) {
  auto curve = [](double d) { return 1.6 * std::exp(-std::pow(std::log(d / 0.85), 2) / 0.5); };
  for (const size_t sessions : {2u, 3u}) {
    std::vector<double> levels = {1.0, 0.7, 1.25};
    levels.resize(sessions);
    TrialSet set = Sessions(curve, levels, 5, 0.10, 77);
    for (Trial& t : set.trials) {
      if (t.session == "session1" && t.spot_diameter_mm == 1.0)
        t.pierce_time_s = *t.pierce_time_s * 2.0;
    }
    const std::vector<DataFlag> flags = CheckCpData(CollectCpData(set));
    EXPECT_TRUE(Only(flags, DataCheck::kTrialOutlier).empty());
    const auto settings = Only(flags, DataCheck::kSettingOutlier);
    ASSERT_FALSE(settings.empty()) << sessions;
    // With three sessions the median polish isolates the setting; with two
    // the pair disagrees and both are named.
    EXPECT_EQ(settings.size(), sessions == 2 ? 2u : 1u);
    EXPECT_EQ(settings[sessions == 2 ? 1 : 0].item, "session1 at 1 mm");
    EXPECT_THAT(settings[0].Text(), HasSubstr("setting_outlier: setting session"));
  }
  // Clean multi-session studies at different levels: settings rarely flagged.
  int flagged = 0, settings = 0;
  for (uint64_t seed = 1; seed <= 60; ++seed) {
    const std::vector<double> levels = {1.0, 0.6 + 0.1 * static_cast<double>(seed % 7), 1.3};
    const TrialSet clean = Sessions(curve, levels, 3 + static_cast<int>(seed % 5),
                                    0.05 + 0.05 * static_cast<double>(seed % 4), 5000 + seed);
    flagged += static_cast<int>(
        Only(CheckCpData(CollectCpData(clean)), DataCheck::kSettingOutlier).size());
    settings += 3 * static_cast<int>(kSpots.size());
  }
  EXPECT_LE(flagged, 0.01 * settings) << flagged << " of " << settings;
}

// Three trials per setting and one of them 30 times off: the median of "the
// other two" of a good trial is dragged halfway to the wild one, so only
// once the wild trial is out of the references are the good ones fair.
TEST(DataChecks, OneWildTrialOfThreeDoesNotTakeItsNeighboursWithIt) {
  auto curve = [](double d) { return 1.6 * std::exp(-std::pow(std::log(d / 0.85), 2) / 2.0); };
  TrialSet set = Draw(curve, kSpots, 3, 0.05, 41);
  set.trials[7].pierce_time_s = *set.trials[7].pierce_time_s * 30.0;
  const std::vector<DataFlag> flags =
      Only(CheckCpData(CollectCpData(set)), DataCheck::kTrialOutlier);
  ASSERT_EQ(flags.size(), 1u);
  EXPECT_EQ(flags[0].item, "t7");
}

// A pierce time recorded in the wrong unit (ms read as s, or a frame count)
// is flagged even where its setting has too few trials for the outlier test.
TEST(DataChecks, ADurationNoPierceOfThatStemAtThatSpotCouldTakeIsFlagged) {
  auto curve = [](double d) { return 1.6 * std::exp(-std::pow(std::log(d / 0.85), 2) / 2.0); };
  TrialSet set = Draw(curve, kSpots, 1, 0.15, 31);  // one trial per setting
  set.trials[3].pierce_time_s = *set.trials[3].pierce_time_s * 1000.0;
  const std::vector<DataFlag> flags = CheckCpData(CollectCpData(set));
  ASSERT_EQ(flags.size(), 1u);
  EXPECT_EQ(flags[0].check, DataCheck::kImplausibleDuration);
  EXPECT_EQ(flags[0].item, "t3");
  EXPECT_THAT(flags[0].detail, HasSubstr("0.00102 times the median of the study's 8 trials"));
  // The paper's own spread of C_p over its whole spot range is far inside it.
  TrialSet paper;
  const double spots[] = {3.79, 3.18, 2.56, 1.94, 1.32, 0.71, 0.09};
  const double cp[] = {0.26, 0.38, 0.64, 0.66, 1.21, 1.72, 0.28};
  for (int i = 0; i < 7; ++i) {
    Trial t;
    t.trial_id = "p" + std::to_string(i);
    t.session = "coarse";
    t.experiment = Experiment::kSpotCoarse;
    t.spot_diameter_mm = spots[i];
    t.stem_diameter_mm = 2.3;
    t.pierce_time_s = 2.3 * spots[i] / cp[i];
    paper.trials.push_back(t);
  }
  EXPECT_TRUE(CheckCpData(CollectCpData(paper)).empty());
}

}  // namespace
}  // namespace stemcut::optimum
