// stemcut plan: following the plan narrows the quoted D* interval more than
// spreading the same trials evenly. The check draws the next trials from
// the true curve with the tests' own generator (draw.h), not from the
// planner's fitted model, and refits.
#include "stemcut/optimum/plan.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "draw.h"

namespace stemcut::optimum {
namespace {

double TrueCurve(double d) {
  return 1.6 * std::exp(-std::pow(std::log(d / 0.85), 2) / (2 * 0.7 * 0.7));
}

// Width of the quoted interval after adding `design`'s trials drawn from
// the truth (seed) to `base`.
std::optional<double> WidthAfter(const TrialSet& base, const PlannedDesign& design, uint64_t seed) {
  TrialSet set = base;
  uint64_t s = seed;
  for (const auto& [spot, count] : design.spots) {
    TrialSet more = Draw(TrueCurve, {spot}, count, 0.15, s++);
    for (Trial& t : more.trials) {
      t.trial_id = "new" + std::to_string(set.trials.size());
      set.trials.push_back(t);
    }
  }
  CpFitOptions o;
  o.profile = false;
  const CpFitResult r = FitCp(CollectCpData(set), o);
  if (!r.quoted.d_star_mm) return std::nullopt;
  return *r.quoted.ci95.hi - *r.quoted.ci95.lo;
}

TEST(Plan, FollowingThePlanNarrowsTheIntervalMoreThanSpreadingEvenly) {
  const std::vector<double> spots = {0.3, 0.5, 0.8, 1.3, 2.2};
  double plan_total = 0.0, even_total = 0.0;
  int wins = 0, studies = 0;
  for (uint64_t study = 1; study <= 6; ++study) {
    const TrialSet base = Draw(TrueCurve, spots, 4, 0.15, 7000 + study);
    PlanOptions p;
    p.trials = 12;
    p.simulations = 15;
    p.seed = study;
    CpFitOptions o;
    o.profile = false;
    const Plan plan = PlanNextTrials(CollectCpData(base), o, p);
    ASSERT_FALSE(plan.designs.empty());
    const PlannedDesign& best = plan.designs.front();
    const PlannedDesign* even = nullptr;
    for (const auto& d : plan.designs) {
      if (d.name == "even over the candidates") even = &d;
    }
    ASSERT_NE(even, nullptr);
    int trials = 0;
    for (const auto& [spot, count] : best.spots) trials += count;
    EXPECT_EQ(trials, 12);
    // Twenty next studies each way, from the truth.
    double plan_sum = 0.0, even_sum = 0.0;
    for (uint64_t k = 0; k < 20; ++k) {
      const auto a = WidthAfter(base, best, 90000 + 100 * study + 10 * k);
      const auto b = WidthAfter(base, *even, 90000 + 100 * study + 10 * k);
      plan_sum += a.value_or(10.0);  // no optimum quoted counts as a very wide interval
      even_sum += b.value_or(10.0);
    }
    std::printf(
        "study %d: plan '%s' predicted %.3f mm; from the truth %.3f mm against %.3f mm spread "
        "evenly\n",
        static_cast<int>(study), best.name.c_str(), best.median_width_mm.value_or(-1),
        plan_sum / 20, even_sum / 20);
    plan_total += plan_sum;
    even_total += even_sum;
    wins += plan_sum < even_sum;
    ++studies;
  }
  EXPECT_LT(plan_total, even_total);
  EXPECT_GE(wins, studies - 1);
}

}  // namespace
}  // namespace stemcut::optimum
