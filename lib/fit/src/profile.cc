#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "stemcut/fit/solver.h"
#include "stemcut/stats/distributions.h"

namespace stemcut::fit {
namespace {

constexpr double kChi2OneDof95 = 3.841458820694124;  // χ²(0.95; 1)

std::vector<double> Values(const FitResult& r) {
  std::vector<double> v;
  for (const auto& p : r.params) v.push_back(p.value);
  return v;
}

}  // namespace

Interval ProfileInterval(const Problem& problem, const FitResult& best, int j,
                         const SolverOptions& base, bool sigma_known) {
  Interval out;
  const double s_min = 2.0 * best.loss_cost;
  const double t = stats::StudentTQuantile(0.975, best.dof);
  const double threshold = sigma_known ? s_min + kChi2OneDof95 : s_min * (1.0 + t * t / best.dof);
  SolverOptions options = base;
  options.fixed_params = {j};
  options.compute_covariance = false;
  const double theta_hat = best.params[j].value;
  const double log_hat = std::log(theta_hat);
  const double se_log = best.params[j].standard_error.value_or(0.1 * theta_hat) / theta_hat;
  constexpr double kMaxLogSpan = 6.907755278982137;  // a factor of 1000 either way

  auto objective = [&](double log_theta, std::vector<double>* warm) -> std::optional<double> {
    std::vector<double> start = *warm;
    start[j] = std::exp(log_theta);
    const FitResult r = Fit(problem, start, options);
    if (!r.usable) return std::nullopt;
    *warm = Values(r);
    return 2.0 * r.loss_cost;
  };

  for (int dir : {-1, +1}) {
    std::vector<double> warm = Values(best);
    double inside = log_hat;
    double step = std::clamp(se_log, 0.01, 0.5);
    std::optional<double> outside;
    std::string note;
    for (int m = 0; m < 60; ++m) {
      const double candidate = inside + dir * step;
      if (std::abs(candidate - log_hat) > kMaxLogSpan) {
        note = dir < 0 ? "unbounded below (within a factor of 1000)"
                       : "unbounded above (within a factor of 1000)";
        break;
      }
      std::vector<double> trial = warm;
      const auto value = objective(candidate, &trial);
      if (!value) {
        note = "a profile fit failed";
        break;
      }
      if (*value > threshold) {
        outside = candidate;
        break;
      }
      inside = candidate;
      warm = trial;
      step *= 1.6;
    }
    if (!outside) {
      out.note += (out.note.empty() ? "" : "; ") + note;
      continue;
    }
    double lo = inside, hi = *outside;
    for (int b = 0; b < 50 && std::abs(hi - lo) > 1e-10; ++b) {
      const double mid = 0.5 * (lo + hi);
      std::vector<double> trial = warm;
      const auto value = objective(mid, &trial);
      if (value && *value <= threshold) {
        lo = mid;
        warm = trial;
      } else {
        hi = mid;
      }
    }
    const double bound = std::exp(0.5 * (lo + hi));
    (dir < 0 ? out.lo : out.hi) = bound;
  }
  return out;
}

}  // namespace stemcut::fit
