// One-way analysis of variance across groups.
#pragma once

#include <span>
#include <string>
#include <vector>

namespace stemcut::stats {

// A group by its moments; from raw data or from a published summary row.
struct GroupMoments {
  int n = 0;
  double mean = 0.0;
  double sd = 0.0;  // sample sd (n − 1 denominator); 0 for n = 1
};

struct AnovaResult {
  bool valid = false;
  std::string reason;
  int groups = 0;
  int n_total = 0;
  double df_between = 0.0;
  double df_within = 0.0;
  double ss_between = 0.0;
  double ss_within = 0.0;
  double f = 0.0;
  double p_value = 1.0;
};

// F = [SS_between / (k − 1)] / [SS_within / (N − k)], p from F(k − 1, N − k).
// Needs k ≥ 2 groups and N > k.
AnovaResult OneWayAnova(std::span<const GroupMoments> groups);
// Moments of a raw sample (n ≥ 1).
GroupMoments MomentsOf(std::span<const double> values);

}  // namespace stemcut::stats
