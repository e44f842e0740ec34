// Statistics against values computed by hand (and, for the distributions,
// against standard tables).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "stemcut/stats/anova.h"
#include "stemcut/stats/descriptive.h"
#include "stemcut/stats/distributions.h"
#include "stemcut/stats/order.h"
#include "stemcut/stats/regression.h"

namespace stemcut::stats {
namespace {

TEST(Descriptive, MeanSdAndStudentTInterval) {
  const std::vector<double> v = {1, 2, 3, 4};
  const SampleSummary s = Summarize(v);
  EXPECT_EQ(s.n, 4);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_NEAR(*s.sd, std::sqrt(5.0 / 3.0), 1e-15);
  // t(0.975, 3) = 3.182446305; half width = 3.182446305 · 1.290994449 / 2.
  const double half = 3.182446305 * std::sqrt(5.0 / 3.0) / 2.0;
  EXPECT_NEAR(*s.ci95_lo, 2.5 - half, 1e-8);
  EXPECT_NEAR(*s.ci95_hi, 2.5 + half, 1e-8);
}

TEST(Descriptive, OneValueHasNoSpread) {
  const std::vector<double> v = {7.0};
  const SampleSummary s = Summarize(v);
  EXPECT_EQ(s.mean, 7.0);
  EXPECT_FALSE(s.sd);
  EXPECT_FALSE(s.ci95_lo);
  EXPECT_THROW(Mean(std::vector<double>{}), std::invalid_argument);
}

TEST(Descriptive, IntervalFromPublishedMoments) {
  const SampleSummary s = SummaryFromMoments(10, 1.72, 0.30);
  // t(0.975, 9) = 2.262157163.
  EXPECT_NEAR(*s.ci95_lo, 1.72 - 2.262157163 * 0.30 / std::sqrt(10.0), 1e-8);
  EXPECT_FALSE(SummaryFromMoments(10, 1.72, std::nullopt).ci95_lo);
}

TEST(Distributions, MatchStandardTables) {
  EXPECT_NEAR(StudentTQuantile(0.975, 9), 2.262157163, 1e-9);
  EXPECT_NEAR(StudentTQuantile(0.975, 1), 12.70620474, 1e-8);
  EXPECT_NEAR(StudentTTwoSidedP(2.262157163, 9), 0.05, 1e-9);
  // F(2, 10) critical value at 5% is 4.102821.
  EXPECT_NEAR(FUpperTail(4.102821, 2, 10), 0.05, 1e-6);
  // F(1, d) = t(d)²: tails agree.
  EXPECT_NEAR(FUpperTail(13.5, 1, 4), StudentTTwoSidedP(std::sqrt(13.5), 4), 1e-12);
  EXPECT_EQ(FUpperTail(0.0, 2, 10), 1.0);
}

TEST(Regression, SlopeInterceptAndInferenceByHand) {
  const std::vector<double> x = {1, 2, 3, 4, 5};
  const std::vector<double> y = {2, 4, 5, 4, 5};
  const LinearFit f = FitLine(x, y);
  ASSERT_TRUE(f.valid) << f.reason;
  // Sxx = 10, Sxy = 6, RSS = 2.4, s² = 0.8, se = √0.08, Syy = 6.
  EXPECT_NEAR(f.slope, 0.6, 1e-12);
  EXPECT_NEAR(f.intercept, 2.2, 1e-12);
  EXPECT_NEAR(f.slope_se, std::sqrt(0.08), 1e-12);
  EXPECT_NEAR(f.t, 0.6 / std::sqrt(0.08), 1e-12);
  EXPECT_NEAR(f.slope_ci95_lo, 0.6 - 3.182446305 * std::sqrt(0.08), 1e-8);
  EXPECT_NEAR(f.slope_ci95_hi, 0.6 + 3.182446305 * std::sqrt(0.08), 1e-8);
  EXPECT_NEAR(f.p_value, 0.12402, 1e-4);
  EXPECT_NEAR(f.r_squared, 0.6, 1e-12);
}

TEST(Regression, RefusesTooFewPointsOrConstantX) {
  EXPECT_FALSE(FitLine(std::vector<double>{1, 2}, std::vector<double>{1, 2}).valid);
  const LinearFit f = FitLine(std::vector<double>{3, 3, 3}, std::vector<double>{1, 2, 3});
  EXPECT_FALSE(f.valid);
  EXPECT_EQ(f.reason, "all x values are equal");
}

// The line alone (no inference) from two points on; the release-time fit
// of a falling fruit uses its crossing of zero.
TEST(Regression, TheLineThroughTwoOrMorePoints) {
  const auto two = LeastSquaresLine(std::vector<double>{1, 3}, std::vector<double>{-1, 3});
  ASSERT_TRUE(two);
  EXPECT_DOUBLE_EQ(two->slope, 2.0);
  EXPECT_DOUBLE_EQ(two->intercept(), -3.0);
  EXPECT_DOUBLE_EQ(two->XAtZero(), 1.5);
  const auto five =
      LeastSquaresLine(std::vector<double>{1, 2, 3, 4, 5}, std::vector<double>{2, 4, 5, 4, 5});
  ASSERT_TRUE(five);
  EXPECT_NEAR(five->slope, 0.6, 1e-12);  // as by hand above
  EXPECT_NEAR(five->intercept(), 2.2, 1e-12);
  EXPECT_NEAR(five->ssx, 10.0, 1e-12);
  EXPECT_FALSE(LeastSquaresLine(std::vector<double>{1}, std::vector<double>{1}));
  EXPECT_FALSE(LeastSquaresLine(std::vector<double>{2, 2}, std::vector<double>{1, 3}));
  EXPECT_FALSE(LeastSquaresLine(std::vector<double>{1, 2}, std::vector<double>{1, NAN}));
  EXPECT_FALSE(LeastSquaresLine(std::vector<double>{1, 2}, std::vector<double>{1}));
}

TEST(Anova, OneWayByHand) {
  const std::vector<double> a = {1, 2, 3}, b = {4, 5, 6};
  const std::vector<GroupMoments> g = {MomentsOf(a), MomentsOf(b)};
  const AnovaResult r = OneWayAnova(g);
  ASSERT_TRUE(r.valid) << r.reason;
  // Grand mean 3.5; SSB = 3·1.5² · 2 = 13.5; SSW = 2 + 2 = 4; F = 13.5 / (4 / 4).
  EXPECT_DOUBLE_EQ(r.ss_between, 13.5);
  EXPECT_DOUBLE_EQ(r.ss_within, 4.0);
  EXPECT_DOUBLE_EQ(r.df_between, 1.0);
  EXPECT_DOUBLE_EQ(r.df_within, 4.0);
  EXPECT_DOUBLE_EQ(r.f, 13.5);
  EXPECT_NEAR(r.p_value, 0.021312, 1e-5);
}

TEST(Anova, FromPublishedMomentsEqualsRawData) {
  const std::vector<double> a = {1.0, 1.5, 2.5}, b = {2.0, 3.0, 4.5, 5.0};
  const AnovaResult raw = OneWayAnova(std::vector<GroupMoments>{MomentsOf(a), MomentsOf(b)});
  const GroupMoments ma = MomentsOf(a), mb = MomentsOf(b);
  const AnovaResult published =
      OneWayAnova(std::vector<GroupMoments>{{ma.n, ma.mean, ma.sd}, {mb.n, mb.mean, mb.sd}});
  EXPECT_NEAR(raw.f, published.f, 1e-12);
  EXPECT_FALSE(OneWayAnova(std::vector<GroupMoments>{ma}).valid);
}

}  // namespace
}  // namespace stemcut::stats

// Order statistics against values worked by hand (and R's quantile(type = 7)).
namespace stemcut::stats {
namespace {

TEST(OrderStatistics, MedianQuantileAndMadByHand) {
  EXPECT_EQ(Median({3.0, 1.0, 2.0}), 2.0);
  EXPECT_EQ(Median({4.0, 1.0, 3.0, 2.0}), 2.5);
  EXPECT_TRUE(std::isnan(Median({})));
  // quantile(c(1, 2, 4, 8, 16), c(0, 0.1, 0.5, 0.9, 1), type = 7) in R:
  // 1.0, 1.4, 4.0, 12.8, 16.0
  const std::vector<double> v{16.0, 1.0, 8.0, 2.0, 4.0};
  EXPECT_DOUBLE_EQ(Quantile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.1), 1.4);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.5), 4.0);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.9), 12.8);
  EXPECT_DOUBLE_EQ(Quantile(v, 1.0), 16.0);
  // |v - 4| = 12, 3, 4, 2, 0: median 3; an outlier does not move it.
  EXPECT_EQ(Mad(v), 3.0);
  EXPECT_EQ(Mad({1.0, 2.0, 3.0, 4.0, 1e9}), 1.0);
  EXPECT_DOUBLE_EQ(MadSigma({1.0, 2.0, 3.0, 4.0, 1e9}), 1.4826);
}

}  // namespace
}  // namespace stemcut::stats
