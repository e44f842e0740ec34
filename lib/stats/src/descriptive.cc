#include "stemcut/stats/descriptive.h"

#include <cmath>
#include <stdexcept>

#include "stemcut/stats/distributions.h"

namespace stemcut::stats {

double Mean(std::span<const double> values) {
  if (values.empty()) throw std::invalid_argument("Mean of an empty sample");
  // Two-pass mean: sum, then correct by the mean residual, for accuracy.
  double sum = 0.0;
  for (double v : values) sum += v;
  const double first = sum / static_cast<double>(values.size());
  double correction = 0.0;
  for (double v : values) correction += v - first;
  return first + correction / static_cast<double>(values.size());
}

std::optional<double> SampleSd(std::span<const double> values) {
  if (values.size() < 2) return std::nullopt;
  const double mean = Mean(values);
  double ss = 0.0;
  for (double v : values) ss += (v - mean) * (v - mean);
  return std::sqrt(ss / static_cast<double>(values.size() - 1));
}

SampleSummary SummaryFromMoments(int n, double mean, std::optional<double> sd) {
  SampleSummary s;
  s.n = n;
  s.mean = mean;
  s.sd = sd;
  if (n >= 2 && sd) {
    const double half = StudentTQuantile(0.975, n - 1) * *sd / std::sqrt(static_cast<double>(n));
    s.ci95_lo = mean - half;
    s.ci95_hi = mean + half;
  }
  return s;
}

SampleSummary Summarize(std::span<const double> values) {
  return SummaryFromMoments(static_cast<int>(values.size()), Mean(values), SampleSd(values));
}

}  // namespace stemcut::stats
