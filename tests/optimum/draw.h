// A study generator of the tests' own (not synth::GenerateStudy): trials at
// given spot diameters with C_p = curve(D) · exp(noise · z), z standard
// normal from Box–Muller on mt19937_64, so the draws do not depend on the
// standard library's distributions.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "stemcut/optimum/cp_fit.h"

namespace stemcut::optimum {

inline constexpr double kStemMm = 2.2;

inline TrialSet Draw(const std::function<double(double)>& curve, const std::vector<double>& spots,
                     int per_spot, double noise, uint64_t seed) {
  std::mt19937_64 engine(seed);
  auto uniform = [&] { return (static_cast<double>(engine() >> 11) + 0.5) / 9007199254740992.0; };
  TrialSet set;
  int id = 0;
  for (double d : spots) {
    for (int k = 0; k < per_spot; ++k) {
      const double z = std::sqrt(-2.0 * std::log(uniform())) * std::cos(2.0 * M_PI * uniform());
      const double cp = curve(d) * std::exp(noise * z);
      Trial t;
      t.trial_id = "t" + std::to_string(id++);
      t.session = "s";
      t.experiment = Experiment::kSpotFine;
      t.spot_diameter_mm = d;
      t.stem_diameter_mm = kStemMm;
      t.pierce_time_s = kStemMm * d / cp;  // C_p = (φ_s / t_p) · φ_ls
      set.trials.push_back(t);
    }
  }
  return set;
}

inline const std::vector<double> kSpots = {0.3, 0.45, 0.6, 0.8, 1.0, 1.3, 1.7, 2.2};

inline CpFitResult FitAuto(const TrialSet& set) {
  CpFitOptions o;
  o.model = "auto";
  o.profile = false;  // the choice of `best` does not depend on the profile intervals
  return FitCp(CollectCpData(set), o);
}

// Every interval of a positive quantity the result reports lies above zero.
inline void ExpectPositiveIntervals(const CpFitResult& r) {
  for (const ModelFit& m : r.models) {
    if (!m.fit.usable || !m.info->has_optimum) continue;
    for (const Estimate* e : {&m.d_star, &m.c_star}) {
      if (e->ci95.lo) {
        EXPECT_GT(*e->ci95.lo, 0.0) << m.name << " " << e->name;
      }
    }
  }
}

}  // namespace stemcut::optimum
