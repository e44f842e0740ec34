// The statistical properties of the fit over many seeded studies: how often
// flat and monotone data show a false optimum, and how often the D*
// intervals cover the truth. Run in the release preset only (label
// "statistical"): under the sanitizers they take minutes and check no code
// path the other fit tests do not.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "optimum/draw.h"
#include "stemcut/optimum/cp_report.h"

namespace stemcut::optimum {
namespace {

using ::testing::HasSubstr;

// Noise alone sometimes draws a convincing bump: no rule that still finds
// real peaks can refuse every one. Over 100 flat studies (48 trials, 12%
// noise) at most 4% may show an optimum; the others say why there is none.
TEST(HonestOptimum, FlatDataHaveNoOptimum) {
  constexpr int kStudies = 100;
  int optima = 0;
  for (uint64_t seed = 1; seed <= kStudies; ++seed) {
    const CpFitResult r = FitAuto(Draw([](double) { return 1.3; }, kSpots, 6, 0.12, seed));
    ExpectPositiveIntervals(r);
    const auto j = FitJson(r, {}, {});
    if (!r.best.empty()) {
      ++optima;
      EXPECT_TRUE(j["reason"].is_null());
      continue;
    }
    EXPECT_EQ(r.Best(), nullptr);
    EXPECT_THAT(r.no_optimum_reason, ::testing::StartsWith("no ")) << seed;
    EXPECT_TRUE(j["best"].is_null());
    EXPECT_EQ(j["reason"], r.no_optimum_reason);
  }
  std::printf("flat studies with an optimum: %d of %d\n", optima, kStudies);
  EXPECT_LE(optima, 4);
}

TEST(HonestOptimum, RisingAndFallingDataHaveNoOptimum) {
  const std::function<double(double)> curves[] = {
      [](double d) { return 0.8 * std::pow(d, 0.7); },   // rising
      [](double d) { return 1.1 * std::pow(d, -0.6); },  // falling
      [](double d) { return 0.5 + 0.6 * d; },            // rising, not a power law
  };
  for (const auto& curve : curves) {
    for (uint64_t seed = 1; seed <= 10; ++seed) {
      const CpFitResult r = FitAuto(Draw(curve, kSpots, 6, 0.12, 100 + seed));
      EXPECT_EQ(r.best, "") << "seed " << seed << ": best " << r.best;
      EXPECT_THAT(r.no_optimum_reason, HasSubstr("no optimum within the tested range"));
      ExpectPositiveIntervals(r);
    }
  }
}

// Timing noise is a fraction of the time, so the scatter of C_p grows with
// its level. With D* near the low edge of the tested range the additive
// model's intervals run short; fitting ln C_p (noise: multiplicative) is the
// noise model of the data, and the sandwich covariance allows for the
// growing spread without it. 200 studies of 64 trials, 20% noise, the true
// model fitted: either interval of D* covers in at least 91% (a true 95%
// gives 95 +- 3% at two binomial sd).
TEST(Coverage, MultiplicativeNoiseModelCoversNearTheLowEdge) {
  constexpr double kTrueDStar = 0.45;
  const std::vector<double> spots = {0.3, 0.4, 0.5, 0.7, 0.9, 1.2, 1.6, 2.2};
  auto curve = [&](double d) {
    return 1.6 * std::exp(-std::pow(std::log(d / kTrueDStar), 2) / (2 * 0.6 * 0.6));
  };
  constexpr int kStudies = 200;
  int additive = 0, sandwich = 0, multiplicative = 0, usable = 0;
  for (uint64_t seed = 1; seed <= kStudies; ++seed) {
    const CpData data = CollectCpData(Draw(curve, spots, 8, 0.2, 5000 + seed));
    CpFitOptions o;
    o.model = "lognormal";
    o.profile = false;
    const CpFitResult a = FitCp(data, o);
    o.sandwich = true;
    const CpFitResult s = FitCp(data, o);
    o.sandwich = false;
    o.noise = NoiseModel::kMultiplicative;
    const CpFitResult m = FitCp(data, o);
    if (!a.models[0].fit.usable || !s.models[0].fit.usable || !m.models[0].fit.usable) continue;
    ++usable;
    auto covers = [&](const Interval& i) {
      return i.lo && i.hi && *i.lo <= kTrueDStar && kTrueDStar <= *i.hi;
    };
    additive += covers(a.models[0].d_star.ci95);
    sandwich += covers(s.models[0].d_star.ci95);
    multiplicative += covers(m.models[0].d_star.ci95);
  }
  std::printf(
      "D* near the low edge, 20%% multiplicative noise, %d studies: covariance interval covers "
      "%.1f%% (additive model), %.1f%% (additive, sandwich), %.1f%% (multiplicative model)\n",
      usable, 100.0 * additive / usable, 100.0 * sandwich / usable,
      100.0 * multiplicative / usable);
  EXPECT_GE(usable, kStudies - 2);
  EXPECT_GE(multiplicative, 0.91 * usable);
  EXPECT_GE(sandwich, 0.91 * usable);
}

}  // namespace
}  // namespace stemcut::optimum
