// Order statistics: quantiles, the median and the median absolute deviation,
// for the robust rules of the fit (bootstrap percentiles, the robust-loss
// scale, trial outliers) and of the video timing (baselines, noise, scores).
#pragma once

#include <vector>

namespace stemcut::stats {

// The p-quantile (0 ≤ p ≤ 1) with linear interpolation between order
// statistics (Hyndman–Fan type 7). `v` must not be empty.
double Quantile(std::vector<double> v, double p);

// The median: the middle value, or the mean of the two middle values of an
// even count. NaN when `v` is empty.
double Median(std::vector<double> v);

// The median absolute deviation from the median, unscaled. NaN when empty.
double Mad(std::vector<double> v);

// 1.4826 × Mad: the standard deviation of normal data, robust to outliers.
double MadSigma(std::vector<double> v);

}  // namespace stemcut::stats
