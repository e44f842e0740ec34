#include "stemcut/stats/regression.h"

#include <cmath>
#include <limits>

#include "stemcut/core/number.h"
#include "stemcut/stats/descriptive.h"
#include "stemcut/stats/distributions.h"

namespace stemcut::stats {

std::optional<Line> LeastSquaresLine(std::span<const double> x, std::span<const double> y) {
  if (x.size() != y.size() || x.size() < 2) return std::nullopt;
  for (size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) return std::nullopt;
  }
  Line line;
  line.mean_x = Mean(x);
  line.mean_y = Mean(y);
  double sxy = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    line.ssx += (x[i] - line.mean_x) * (x[i] - line.mean_x);
    sxy += (x[i] - line.mean_x) * (y[i] - line.mean_y);
  }
  if (!(line.ssx > 0.0)) return std::nullopt;
  line.slope = sxy / line.ssx;
  return line;
}

LinearFit FitLine(std::span<const double> x, std::span<const double> y) {
  LinearFit fit;
  fit.n = static_cast<int>(x.size());
  if (x.size() != y.size()) {
    fit.reason = "x and y have different lengths";
    return fit;
  }
  if (fit.n < 3) {
    fit.reason =
        "needs at least 3 points for a slope with an uncertainty, have " + std::to_string(fit.n);
    return fit;
  }
  for (size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) {
      fit.reason = "a value is not finite";
      return fit;
    }
  }
  const std::optional<Line> line = LeastSquaresLine(x, y);
  if (!line) {
    fit.reason = "all x values are equal";
    return fit;
  }
  const double sxx = line->ssx;
  double syy = 0.0;
  for (double v : y) syy += (v - line->mean_y) * (v - line->mean_y);
  fit.slope = line->slope;
  fit.intercept = line->intercept();
  double rss = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    const double r = y[i] - (fit.intercept + fit.slope * x[i]);
    rss += r * r;
  }
  const double dof = fit.n - 2;
  fit.slope_se = std::sqrt(rss / dof / sxx);
  const double tq = StudentTQuantile(0.975, dof);
  fit.slope_ci95_lo = fit.slope - tq * fit.slope_se;
  fit.slope_ci95_hi = fit.slope + tq * fit.slope_se;
  if (fit.slope_se > 0.0) {
    fit.t = fit.slope / fit.slope_se;
    fit.p_value = StudentTTwoSidedP(fit.t, dof);
  } else {
    // A perfect line: the slope is known exactly.
    fit.t = fit.slope == 0.0 ? 0.0 : kInfinity;
    fit.p_value = fit.slope == 0.0 ? 1.0 : 0.0;
  }
  fit.r_squared = syy > 0.0 ? 1.0 - rss / syy : 1.0;
  // Values near the ends of double's range overflow the sums: no verdict
  // from numbers that are not numbers.
  for (const double v : {fit.slope, fit.intercept, fit.slope_se, fit.p_value, fit.slope_ci95_lo,
                         fit.slope_ci95_hi}) {
    if (!std::isfinite(v)) {
      fit.reason = "the fit is not finite (values too large or too small to compute with)";
      return fit;
    }
  }
  fit.valid = true;
  return fit;
}

}  // namespace stemcut::stats
