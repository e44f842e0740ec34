#include "stemcut/stats/anova.h"

#include <cmath>

#include "stemcut/stats/descriptive.h"
#include "stemcut/stats/distributions.h"

namespace stemcut::stats {

GroupMoments MomentsOf(std::span<const double> values) {
  GroupMoments m;
  m.n = static_cast<int>(values.size());
  m.mean = Mean(values);
  m.sd = SampleSd(values).value_or(0.0);
  return m;
}

AnovaResult OneWayAnova(std::span<const GroupMoments> groups) {
  AnovaResult r;
  r.groups = static_cast<int>(groups.size());
  double weighted_sum = 0.0;
  for (const auto& g : groups) {
    r.n_total += g.n;
    weighted_sum += g.n * g.mean;
    if (!std::isfinite(g.mean) || !std::isfinite(g.sd)) {
      r.reason = "a group's mean or sd is not finite";
      return r;
    }
  }
  if (r.groups < 2) {
    r.reason = "needs at least 2 groups, have " + std::to_string(r.groups);
    return r;
  }
  if (r.n_total <= r.groups) {
    r.reason = "needs more observations than groups (N = " + std::to_string(r.n_total) +
               ", k = " + std::to_string(r.groups) + ")";
    return r;
  }
  const double grand_mean = weighted_sum / r.n_total;
  for (const auto& g : groups) {
    r.ss_between += g.n * (g.mean - grand_mean) * (g.mean - grand_mean);
    r.ss_within += (g.n - 1) * g.sd * g.sd;
  }
  r.df_between = r.groups - 1;
  r.df_within = r.n_total - r.groups;
  const double ms_within = r.ss_within / r.df_within;
  if (!(ms_within > 0.0)) {
    r.reason = "no variation within groups";
    return r;
  }
  r.f = (r.ss_between / r.df_between) / ms_within;
  if (!std::isfinite(r.f) || !std::isfinite(ms_within)) {
    r.reason = "the F statistic is not finite (values too large or too small to compute with)";
    return r;
  }
  r.p_value = FUpperTail(r.f, r.df_between, r.df_within);
  r.valid = std::isfinite(r.p_value);
  if (!r.valid) r.reason = "the p-value is not finite";
  return r;
}

}  // namespace stemcut::stats
