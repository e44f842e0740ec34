// fit::ProfileInterval against oracles computed here without the solver:
// a straight line, whose profile is exactly quadratic (the interval is the
// textbook t interval), and NIST's Misra1a, whose profile in b2 has a
// closed form (b1 enters linearly) and whose profile in b1 is minimised
// over b2 by a golden-section search, both from NIST's certified residual
// sum of squares.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "nist.h"
#include "stemcut/fit/solver.h"
#include "test_util.h"

namespace stemcut::fit {
namespace {

// Student t quantiles from R: qt(0.975, 8) and qt(0.975, 12).
constexpr double kT975Dof8 = 2.306004135204166;
constexpr double kT975Dof12 = 2.178812829667228;

// The root of f on [lo, hi] (f changes sign there), by bisection.
double Root(const std::function<double(double)>& f, double lo, double hi) {
  const bool rising = f(hi) > f(lo);
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    ((f(mid) > 0.0) == rising ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

// The minimum of a unimodal f on [lo, hi], by golden-section search.
double Minimum(const std::function<double(double)>& f, double lo, double hi) {
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double a = lo, b = hi, c = b - g * (b - a), d = a + g * (b - a);
  for (int i = 0; i < 300; ++i) {
    if (f(c) < f(d))
      b = d;
    else
      a = c;
    c = b - g * (b - a);
    d = a + g * (b - a);
  }
  return f(0.5 * (a + b));
}

TEST(ProfileInterval, OfALineIsTheTInterval) {
  const std::vector<double> x = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  const std::vector<double> y = {3.1, 4.8, 7.2, 8.9, 11.3, 12.8, 15.2, 17.1, 18.7, 21.2};
  Observations obs;
  obs.y = y;
  const Problem line = MakeCurveProblem([x](const auto* p, int i) { return p[0] + p[1] * x[i]; },
                                        {{"a", true}, {"b", true}}, obs);
  const FitResult best = Fit(line, {1.0, 1.0});
  ASSERT_TRUE(best.usable) << best.problem;
  // The textbook slope, intercept and their standard errors.
  const double n = x.size();
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    sx += x[i], sy += y[i], sxx += x[i] * x[i], sxy += x[i] * y[i];
  }
  const double ssx = sxx - sx * sx / n;
  const double b = (sxy - sx * sy / n) / ssx, a = sy / n - b * sx / n;
  double rss = 0;
  for (size_t i = 0; i < x.size(); ++i) rss += std::pow(y[i] - a - b * x[i], 2);
  const double s2 = rss / (n - 2);
  const double se_b = std::sqrt(s2 / ssx), se_a = std::sqrt(s2 * (1.0 / n + sx * sx / n / n / ssx));

  const Interval slope = ProfileInterval(line, best, 1, {}, false);
  ASSERT_TRUE(slope.lo && slope.hi) << slope.note;
  EXPECT_NEAR(*slope.lo, b - kT975Dof8 * se_b, 1e-9 * b);
  EXPECT_NEAR(*slope.hi, b + kT975Dof8 * se_b, 1e-9 * b);
  const Interval intercept = ProfileInterval(line, best, 0, {}, false);
  ASSERT_TRUE(intercept.lo && intercept.hi) << intercept.note;
  EXPECT_NEAR(*intercept.lo, a - kT975Dof8 * se_a, 1e-9 * a);
  EXPECT_NEAR(*intercept.hi, a + kT975Dof8 * se_a, 1e-9 * a);
}

TEST(ProfileInterval, OfNistMisra1aMatchesItsProfileComputedApart) {
  const testing::NistProblem nist =
      testing::ReadNist(testing::SourcePath("tests/data/nist/Misra1a.dat"));
  const Problem problem = testing::MakeNistFitProblem(nist);
  const FitResult best = Fit(problem, nist.certified_values);
  ASSERT_TRUE(best.usable) << best.problem;
  ASSERT_EQ(best.dof, 12);
  const double threshold = nist.certified_rss * (1.0 + kT975Dof12 * kT975Dof12 / 12.0);
  const std::vector<double>& x = nist.x1;
  const std::vector<double>& y = nist.y;
  // S(b1, b2) and its minimum over b1 for a fixed b2 (b1 enters linearly).
  const auto rss = [&](double b1, double b2) {
    double s = 0;
    for (size_t i = 0; i < x.size(); ++i) s += std::pow(y[i] - b1 * (1 - std::exp(-b2 * x[i])), 2);
    return s;
  };
  const auto profile_b2 = [&](double b2) {
    double yg = 0, gg = 0;
    for (size_t i = 0; i < x.size(); ++i) {
      const double g = 1 - std::exp(-b2 * x[i]);
      yg += y[i] * g, gg += g * g;
    }
    return rss(yg / gg, b2);
  };
  const auto profile_b1 = [&](double b1) {
    const double b2_hat = nist.certified_values[1];
    return Minimum([&](double log_b2) { return rss(b1, std::exp(log_b2)); }, std::log(b2_hat) - 2.0,
                   std::log(b2_hat) + 2.0);
  };
  const double b1 = nist.certified_values[0], b2 = nist.certified_values[1];
  const auto crossing = [&](const std::function<double(double)>& profile, double from, double to) {
    return Root([&](double v) { return profile(v) - threshold; }, from, to);
  };

  const Interval i2 = ProfileInterval(problem, best, 1, {}, false);
  ASSERT_TRUE(i2.lo && i2.hi) << i2.note;
  EXPECT_NEAR(*i2.lo, crossing(profile_b2, 0.5 * b2, b2), 1e-8 * b2);
  EXPECT_NEAR(*i2.hi, crossing(profile_b2, b2, 2.0 * b2), 1e-8 * b2);
  const Interval i1 = ProfileInterval(problem, best, 0, {}, false);
  ASSERT_TRUE(i1.lo && i1.hi) << i1.note;
  EXPECT_NEAR(*i1.lo, crossing(profile_b1, 0.5 * b1, b1), 1e-8 * b1);
  EXPECT_NEAR(*i1.hi, crossing(profile_b1, b1, 2.0 * b1), 1e-8 * b1);
  // Nonlinear: the profile interval is not the symmetric Wald one.
  EXPECT_GT(std::abs((*i1.hi - b1) - (b1 - *i1.lo)), 1e-3 * b1);
}

}  // namespace
}  // namespace stemcut::fit
