// Do the 95% intervals of D* cover the true D* about 95% of the time? Over
// many seeded synthetic studies with a known curve (the lognormal itself, so
// the model is right), count how often each interval contains the truth.
//
// Tolerance: with 400 studies a true 95% coverage gives counts within
// 95% ± 2.2% (two binomial sd) nearly always; we accept 91%–98.5% for the
// covariance and profile intervals. The bootstrap's percentile interval is
// known to run a little short at n = 10 per setting; we accept 88%–99% over
// 120 studies.
#include <gtest/gtest.h>

#include <cstdio>

#include "stemcut/optimum/cp_fit.h"
#include "stemcut/synth/study.h"

namespace stemcut::optimum {
namespace {

constexpr double kTrueDStar = 0.85;

CpData Study(uint64_t seed) {
  synth::StudyOptions o;
  o.spot_diameters_mm = {0.3, 0.5, 0.7, 0.9, 1.2, 1.6, 2.2};
  o.timing_noise = 0.15;
  o.seed = seed;
  TrialSet set;
  set.trials = synth::GenerateStudy(
      synth::ParseTrueCurve("lognormal:c_star_mm2_s=1.6,d_star_mm=0.85,s=0.7"), o);
  return CollectCpData(set);
}

bool Covers(const Interval& i) {
  return i.lo && i.hi && *i.lo <= kTrueDStar && kTrueDStar <= *i.hi;
}

TEST(Coverage, CovarianceAndProfileIntervalsOfDStar) {
  constexpr int kStudies = 400;
  int covariance = 0, profile = 0, usable = 0;
  CpFitOptions options;
  options.model = "lognormal";
  for (int seed = 1; seed <= kStudies; ++seed) {
    const CpFitResult r = FitCp(Study(1000 + seed), options);
    const ModelFit& m = r.models[0];
    if (!m.fit.usable) continue;
    ++usable;
    covariance += Covers(m.d_star.ci95);
    profile += Covers(m.d_star.ci95_profile);
  }
  std::printf("D* coverage over %d studies: covariance %d (%.1f%%), profile %d (%.1f%%)\n", usable,
              covariance, 100.0 * covariance / usable, profile, 100.0 * profile / usable);
  EXPECT_EQ(usable, kStudies);
  EXPECT_GE(covariance, 0.91 * usable);
  EXPECT_LE(covariance, 0.985 * usable);
  EXPECT_GE(profile, 0.91 * usable);
  EXPECT_LE(profile, 0.985 * usable);
}

TEST(Coverage, BootstrapIntervalOfDStar) {
  constexpr int kStudies = 120;
  int covered = 0;
  CpFitOptions options;
  options.model = "lognormal";
  options.profile = false;
  options.bootstrap = 200;
  for (int seed = 1; seed <= kStudies; ++seed) {
    options.seed = seed;
    const CpFitResult r = FitCp(Study(5000 + seed), options);
    covered += Covers(r.models[0].d_star.ci95_bootstrap);
  }
  std::printf("D* bootstrap coverage: %d of %d (%.1f%%)\n", covered, kStudies,
              100.0 * covered / kStudies);
  EXPECT_GE(covered, 0.88 * kStudies);
  EXPECT_LE(covered, 0.99 * kStudies);
}

}  // namespace
}  // namespace stemcut::optimum
