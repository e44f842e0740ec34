// Descriptive statistics of a sample.
#pragma once

#include <optional>
#include <span>

namespace stemcut::stats {

// Mean, sample standard deviation (n − 1 denominator) and the Student-t 95%
// confidence interval of the mean, mean ± t(0.975, n − 1) · sd / √n.
struct SampleSummary {
  int n = 0;
  double mean = 0.0;
  std::optional<double> sd;       // needs n ≥ 2
  std::optional<double> ci95_lo;  // needs n ≥ 2
  std::optional<double> ci95_hi;
};

double Mean(std::span<const double> values);                     // requires a non-empty sample
std::optional<double> SampleSd(std::span<const double> values);  // nullopt for n < 2
// Summary of a non-empty sample.
SampleSummary Summarize(std::span<const double> values);
// The same interval from published n, mean and sd (a summary row).
SampleSummary SummaryFromMoments(int n, double mean, std::optional<double> sd);

}  // namespace stemcut::stats
