// Ordinary least-squares line y = intercept + slope · x with inference on the slope.
#pragma once

#include <optional>
#include <span>
#include <string>

namespace stemcut::stats {

// The least-squares line through the points: the means, the spread of x
// and the slope.
struct Line {
  double mean_x = 0.0, mean_y = 0.0;
  double ssx = 0.0;  // Σ (x − mean_x)², > 0
  double slope = 0.0;
  double intercept() const { return mean_y - slope * mean_x; }
  // Where the line crosses y = 0 (needs a slope other than 0).
  double XAtZero() const { return mean_x - mean_y / slope; }
};
// The line, for two or more finite points of the same count with x not all
// equal; nullopt otherwise. FitLine adds the inference on the slope.
std::optional<Line> LeastSquaresLine(std::span<const double> x, std::span<const double> y);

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
