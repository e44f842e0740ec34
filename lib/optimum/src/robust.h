// Order statistics shared by the fit (bootstrap percentiles, the automatic
// robust-loss scale) and the data checks (trial outliers).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

namespace stemcut::optimum {

// The p-quantile with linear interpolation between order statistics
// (Hyndman–Fan type 7). v must not be empty.
inline double Quantile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double h = (static_cast<double>(v.size()) - 1.0) * p;
  const size_t lo = static_cast<size_t>(std::floor(h));
  if (lo + 1 >= v.size()) return v.back();
  return v[lo] + (h - static_cast<double>(lo)) * (v[lo + 1] - v[lo]);
}

inline double Median(std::vector<double> v) {
  return Quantile(std::move(v), 0.5);
}

// Median absolute deviation from the median (unscaled).
inline double Mad(std::vector<double> v) {
  const double med = Median(v);
  for (double& x : v) x = std::abs(x - med);
  return Median(std::move(v));
}

}  // namespace stemcut::optimum
