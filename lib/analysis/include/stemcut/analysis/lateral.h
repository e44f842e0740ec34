// Does the lateral laser speed change the cut velocity? (the paper's Table I)
//
// For each (session, spot diameter) with cut data at known lateral speeds:
//  * least-squares regression of v_c on v_l, with the slope's 95% CI and the
//    two-sided p-value of H0: slope = 0 (Student t, n − 2 dof). Points are the
//    trials when per-trial data exist, else the published means;
//  * a one-way ANOVA of v_c across speeds when the within-speed spread is
//    known: from per-trial data, or from published n and sd of v_c;
//  * a one-line verdict at the chosen alpha.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "stemcut/stats/anova.h"
#include "stemcut/stats/regression.h"
#include "stemcut/trials/trial.h"

namespace stemcut {

struct LateralOptions {
  double alpha = 0.05;  // significance level of the verdict, in (0, 1)

  bool Validate(std::string* error) const;
};

struct LateralGroup {
  std::string session;
  double spot_diameter_mm = 0.0;
  bool per_trial = false;  // points are trials (true) or published means (false)
  int n_points = 0;
  int n_speeds = 0;
  double lateral_speed_min_mm_s = 0.0;
  double lateral_speed_max_mm_s = 0.0;
  double cut_velocity_mean_mm_s = 0.0;  // mean over the points
  stats::LinearFit regression;
  stats::AnovaResult anova;
  std::string verdict;  // one line
};

struct LateralResult {
  double alpha = 0.05;
  std::vector<LateralGroup> groups;
  std::string verdict;  // all groups' verdicts, one per line
};

LateralResult AnalyzeLateral(const TrialSet& set, const LateralOptions& options = {});

}  // namespace stemcut
