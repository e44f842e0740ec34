// Does the interval the fit says to quote (QuotedOptimum: the model-averaged
// D* with its unconditional error) cover the true D*? Over 400 seeded
// studies in each of four regimes, drawn by the tests' own generator
// (draw.h: C_p = curve(D) · exp(noise · z), timing noise a fraction of the
// time), fitted with --model auto and the default options, as a lab would
// run it. The truth is a lognormal peak; the fit ranks every model and
// averages the peaked ones by Akaike weight.
//
// Coverage is counted over the studies for which an optimum is quoted; the
// others (the fit says "no optimum within the tested range", right near an
// edge when the data cannot place the peak inside) are counted apart. A
// true 95% gives counts within ±2.2% (two binomial sd) nearly always; the
// target is at least 93% in every regime.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "draw.h"

namespace stemcut::optimum {
namespace {

struct Regime {
  const char* name;
  double d_star_mm, width, noise;
  std::vector<double> spots;
  int per_spot;
  uint64_t seed;
};

struct Tally {
  int studies = 0, quoted = 0, covered = 0;
};

Tally Run(const Regime& g, int studies, NoiseModel noise) {
  Tally t;
  auto curve = [&](double d) {
    return 1.6 * std::exp(-std::pow(std::log(d / g.d_star_mm), 2) / (2 * g.width * g.width));
  };
  for (int i = 0; i < studies; ++i) {
    CpFitOptions o;  // --model auto
    o.noise = noise;
    o.profile = false;  // the profile interval can only widen the quoted one
    const CpFitResult r = FitCp(
        CollectCpData(Draw(curve, g.spots, g.per_spot, g.noise, g.seed + static_cast<uint64_t>(i))),
        o);
    ++t.studies;
    const QuotedOptimum& q = r.quoted;
    if (!q.d_star_mm) {
      EXPECT_TRUE(r.best.empty()) << "a best model without a quoted D*";
      continue;
    }
    ++t.quoted;
    EXPECT_FALSE(r.best.empty());
    if (!q.ci95.lo || !q.ci95.hi) {
      ADD_FAILURE() << "a quoted D* without both interval bounds";
      continue;
    }
    EXPECT_GT(*q.ci95.lo, 0.0);
    EXPECT_LE(*q.ci95.lo, *q.d_star_mm);
    EXPECT_GE(*q.ci95.hi, *q.d_star_mm);
    const bool hit = *q.ci95.lo <= g.d_star_mm && g.d_star_mm <= *q.ci95.hi;
    t.covered += hit;
  }
  return t;
}

// Wilson's 95% interval for a binomial proportion, for the printed figures.
void Print(const Regime& g, NoiseModel noise, const Tally& t) {
  const double n = t.quoted, p = n > 0 ? t.covered / n : 0.0, z = 1.96;
  const double centre = (p + z * z / (2 * n)) / (1 + z * z / n);
  const double half = z * std::sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n);
  std::printf(
      "quoted D* interval, %s (true D* %.2f mm, %zu spots x %d, %.0f%% noise), %s fit: %d studies, "
      "%d quoted, covers %d = %.1f%% (95%% CI %.1f-%.1f%%)\n",
      g.name, g.d_star_mm, g.spots.size(), g.per_spot, 100 * g.noise, ToString(noise), t.studies,
      t.quoted, t.covered, 100 * p, 100 * (centre - half), 100 * (centre + half));
}

constexpr int kStudies = 400;

// Under the default (additive) noise model and the multiplicative one.
void ExpectCovers(const Regime& g, int min_quoted) {
  for (NoiseModel noise : {NoiseModel::kAdditive, NoiseModel::kMultiplicative}) {
    const Tally t = Run(g, kStudies, noise);
    Print(g, noise, t);
    EXPECT_GE(t.quoted, min_quoted) << g.name << ", " << ToString(noise);
    EXPECT_GE(t.covered, 0.93 * t.quoted) << g.name << ", " << ToString(noise);
    EXPECT_LE(t.covered, 0.995 * t.quoted)
        << g.name << ", " << ToString(noise) << ": far wider than 95%";
  }
}

TEST(QuotedCoverage, Easy) {
  ExpectCovers({"easy", 0.85, 0.7, 0.15, kSpots, 8, 20000}, kStudies - 4);
}

TEST(QuotedCoverage, FiveSpotsAndTwentyFivePercentNoise) {
  ExpectCovers({"5 spots, 25% noise", 0.85, 0.7, 0.25, {0.3, 0.55, 0.9, 1.4, 2.2}, 10, 30000},
               kStudies - 20);
}

TEST(QuotedCoverage, OptimumNearTheLowEdge) {
  ExpectCovers(
      {"near the low edge", 0.45, 0.6, 0.2, {0.3, 0.4, 0.5, 0.7, 0.9, 1.2, 1.6, 2.2}, 8, 40000},
      kStudies / 2);
}

TEST(QuotedCoverage, OptimumNearTheHighEdge) {
  ExpectCovers(
      {"near the high edge", 1.8, 0.6, 0.2, {0.3, 0.5, 0.7, 0.9, 1.2, 1.5, 1.9, 2.4}, 8, 50000},
      kStudies / 2);
}

}  // namespace
}  // namespace stemcut::optimum
