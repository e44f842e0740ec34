// The cut-time model: how long the laser needs to cut a stem.
//
// A stem of diameter φ_s has cross-section π φ_s² / 4; the laser etches area
// at a rate set by C_p(D). The model is
//   t_c = k · (π φ_s² / 4) / C_p(D),
// with one factor k fitted on cut trials. Cut times are positive and their
// errors multiplicative, so k is fitted in log space: ln t_c = ln k + ln a,
// a = (π φ_s² / 4) / C_p(D). Each point is a trial, or a published mean of n
// trials weighted by n. The residual spread s (of ln t for one trial) gives a
// 95% prediction interval for a new cut:
//   ln t ∈ ln k + ln a ± t(0.975, m − 1) · s · √(1 + 1 / Σn),   m points.
// Lack of fit inflates s and so widens the interval: the model is reported
// with its residuals, however poorly it fits.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "stemcut/trials/trial.h"

namespace stemcut::tune {

struct CutPoint {
  std::string label;
  double spot_diameter_mm = 0.0;
  double stem_diameter_mm = 0.0;
  double cut_time_s = 0.0;
  int n = 1;
};

// Cut trials and cut summary rows (any experiment with a cut time).
std::vector<CutPoint> CollectCutPoints(const TrialSet& set);

struct CutPointFit {
  CutPoint point;
  double predicted_s = 0.0;
  double ratio = 0.0;  // observed / predicted
};

struct CutTimeModel {
  bool usable = false;
  std::string problem;
  double k = 0.0;
  double log_sd = 0.0;              // s, per trial, in ln t
  int points = 0;                   // m
  int trials = 0;                   // Σ n
  double r2_log = 0.0;              // R² of ln t (can be negative: worse than a constant)
  double rms_relative_error = 0.0;  // sqrt(mean over points of (ratio − 1)², weighted by n)
  std::vector<CutPointFit> residuals;

  // Mean (median, in log space) cut time and its upper 95% prediction bound.
  double Predict(double stem_diameter_mm, double cp_mm2_s) const;
  double PredictUpper95(double stem_diameter_mm, double cp_mm2_s) const;
  double t_quantile = 0.0;
};

CutTimeModel FitCutTime(const std::vector<CutPoint>& points,
                        const std::function<double(double)>& cp_of_spot);

}  // namespace stemcut::tune
