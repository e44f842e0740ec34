// Ordinary least-squares line y = intercept + slope · x with inference on the slope.
#pragma once

#include <span>
#include <string>

namespace stemcut::stats {

struct LinearFit {
  bool valid = false;
  std::string reason;  // why the fit is not valid (too few points, x constant)
  int n = 0;
  double slope = 0.0;
  double intercept = 0.0;
  double slope_se = 0.0;  // standard error of the slope, from s² = RSS / (n − 2)
  double slope_ci95_lo = 0.0;
  double slope_ci95_hi = 0.0;
  double t = 0.0;        // slope / slope_se
  double p_value = 1.0;  // two-sided, H0: slope = 0, Student t with n − 2 dof
  double r_squared = 0.0;
};

// Fits the line. Needs n ≥ 3 points (one residual degree of freedom) and x not constant.
LinearFit FitLine(std::span<const double> x, std::span<const double> y);

}  // namespace stemcut::stats
