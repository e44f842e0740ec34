#include "stemcut/fit/solver.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace stemcut::fit {
namespace {

using ::testing::HasSubstr;

// y = a · exp(−b x) on exact data: the fit recovers a and b.
Problem ExpProblem(std::vector<double> x, std::vector<double> y, bool positive) {
  Observations obs;
  obs.y = std::move(y);
  return MakeCurveProblem(
      [x](const auto* p, int i) {
        using std::exp;
        return p[0] * exp(-p[1] * x[i]);
      },
      {{"a", positive}, {"b", positive}}, obs);
}

// The robust losses' weights against their formulas (Huber: 1 within the
// scale a, a / |r| beyond; Cauchy: 1 / (1 + r^2 / a^2)).
TEST(LossWeight, MatchesTheLossFormulas) {
  EXPECT_EQ(LossWeight(LossType::kNone, 2.0, 100.0), 1.0);
  EXPECT_DOUBLE_EQ(LossWeight(LossType::kHuber, 2.0, 1.5), 1.0);
  EXPECT_DOUBLE_EQ(LossWeight(LossType::kHuber, 2.0, 8.0), 2.0 / 8.0);
  EXPECT_DOUBLE_EQ(LossWeight(LossType::kHuber, 2.0, -8.0), 2.0 / 8.0);
  EXPECT_DOUBLE_EQ(LossWeight(LossType::kCauchy, 2.0, 3.0), 1.0 / (1.0 + 9.0 / 4.0));
}

TEST(Solver, RecoversExactParametersInNaturalAndLogSpace) {
  std::vector<double> x, y;
  for (int i = 0; i < 10; ++i) {
    x.push_back(i * 0.5);
    y.push_back(3.0 * std::exp(-0.7 * i * 0.5) * (1.0 + 0.01 * ((i % 3) - 1)));
  }
  for (bool positive : {false, true}) {
    const FitResult r = Fit(ExpProblem(x, y, positive), {1.0, 0.1});
    ASSERT_TRUE(r.usable) << r.problem;
    EXPECT_EQ(r.termination, "CONVERGENCE");
    EXPECT_NEAR(r.Value("a"), 3.0, 0.05);
    EXPECT_NEAR(r.Value("b"), 0.7, 0.02);
    EXPECT_EQ(r.n, 10);
    EXPECT_EQ(r.p, 2);
    EXPECT_EQ(r.dof, 8);
    EXPECT_NEAR(r.reduced_chi2, r.chi2 / 8, 1e-15);
    EXPECT_NEAR(r.rmse, std::sqrt(r.chi2 / 10), 1e-15);
    EXPECT_NEAR(r.aic, 10 * std::log(r.chi2 / 10) + 4, 1e-9);
    EXPECT_NEAR(r.aicc, r.aic + 2.0 * 2 * 3 / 7, 1e-9);
    EXPECT_NEAR(r.bic, 10 * std::log(r.chi2 / 10) + 2 * std::log(10.0), 1e-9);
    EXPECT_GT(r.r2, 0.99);
    EXPECT_NEAR(r.correlation[0], 1.0, 1e-12);
    EXPECT_NEAR(r.correlation[1], r.correlation[2], 1e-12);
    EXPECT_FALSE(r.sigma_known);
    EXPECT_THAT(r.FullReport(), HasSubstr("scaled by the residual variance"));
    EXPECT_THAT(r.BriefReport(), HasSubstr("CONVERGENCE"));
  }
  // Natural- and log-space fits reach the same optimum and the same p-space errors.
  const FitResult a = Fit(ExpProblem(x, y, false), {1.0, 0.1});
  const FitResult b = Fit(ExpProblem(x, y, true), {1.0, 0.1});
  EXPECT_NEAR(a.Value("a"), b.Value("a"), 1e-8);
  EXPECT_NEAR(*a.params[1].standard_error, *b.params[1].standard_error, 1e-8);
}

TEST(Solver, KnownSigmaIsNotRescaled) {
  const std::vector<double> x = {0, 1, 2, 3, 4, 5};
  std::vector<double> y;
  for (double v : x) y.push_back(2.0 + 0.5 * v + (v == 2 ? 0.1 : 0.0));
  Observations obs;
  obs.y = y;
  obs.weights.assign(x.size(), 1.0 / 0.2);  // σ = 0.2
  obs.sigma_known = true;
  const Problem line = MakeCurveProblem([x](const auto* p, int i) { return p[0] + p[1] * x[i]; },
                                        {{"c", false}, {"m", false}}, obs);
  const FitResult r = Fit(line, {0.0, 0.0});
  ASSERT_TRUE(r.usable) << r.problem;
  // For a straight line, var(m) = σ² / Sxx with Sxx = 17.5.
  EXPECT_NEAR(*r.params[1].standard_error, 0.2 / std::sqrt(17.5), 1e-10);
  EXPECT_TRUE(r.sigma_known);
}

TEST(Solver, RobustLossResistsAnOutlier) {
  std::vector<double> x, y;
  for (int i = 0; i < 12; ++i) {
    x.push_back(i);
    y.push_back(1.0 + 2.0 * i + 0.05 * ((i * 7) % 5 - 2));
  }
  y[5] += 30.0;
  Observations obs;
  obs.y = y;
  const Problem line = MakeCurveProblem([x](const auto* p, int i) { return p[0] + p[1] * x[i]; },
                                        {{"c", false}, {"m", false}}, obs);
  const FitResult plain = Fit(line, {0.0, 1.0});
  EXPECT_GT(std::abs(plain.Value("c") - 1.0), 1.0) << "least squares is pulled by the outlier";
  // Huber is convex: from any start it finds the one M-estimate, which the
  // outlier moves by about loss_scale / (n − 1).
  SolverOptions huber;
  huber.loss = LossType::kHuber;
  huber.loss_scale = 0.2;
  const FitResult h = Fit(line, {0.0, 1.0}, huber);
  ASSERT_TRUE(h.usable) << h.problem;
  EXPECT_NEAR(h.Value("c"), 1.0, 0.1);
  EXPECT_NEAR(h.Value("m"), 2.0, 0.02);
  // Cauchy is not convex; started from the Huber solution it rejects the outlier fully.
  SolverOptions cauchy_options = huber;
  cauchy_options.loss = LossType::kCauchy;
  const FitResult cauchy = Fit(line, {h.Value("c"), h.Value("m")}, cauchy_options);
  ASSERT_TRUE(cauchy.usable) << cauchy.problem;
  EXPECT_NEAR(cauchy.Value("c"), 1.0, 0.05);
  EXPECT_NEAR(cauchy.Value("m"), 2.0, 0.01);
  EXPECT_GT(std::abs(cauchy.residuals[5]), 25.0);
}

// A setting the solver cannot honour is reported with its Given and Used
// values, and what ran is what the report says (the solver's own message).
TEST(Solver, ASettingItCannotUseIsReportedAsGivenAndUsed) {
  const Problem decay =
      ExpProblem({0, 1, 2, 3, 4, 5}, {5, 3.0327, 1.8394, 1.1157, 0.6767, 0.4104}, true);
  SolverOptions tiny;
  tiny.small_solver = true;
  tiny.compute_covariance = false;
  const FitResult served = Fit(decay, {1.0, 1.0}, tiny);
  ASSERT_TRUE(served.usable) << served.problem;
  EXPECT_THAT(served.message, ::testing::StartsWith("TinySolver"));
  EXPECT_TRUE(served.changed_settings.empty());
  EXPECT_THAT(served.FullReport(), ::testing::Not(HasSubstr("Settings changed")));

  SolverOptions robust_tiny = tiny;
  robust_tiny.loss = LossType::kHuber;
  const FitResult fallen_back = Fit(decay, {1.0, 1.0}, robust_tiny);
  ASSERT_TRUE(fallen_back.usable) << fallen_back.problem;
  EXPECT_THAT(fallen_back.message, ::testing::Not(::testing::StartsWith("TinySolver")));
  ASSERT_EQ(fallen_back.changed_settings.size(), 1u);
  EXPECT_EQ(fallen_back.changed_settings[0].setting, "small_solver");
  EXPECT_EQ(fallen_back.changed_settings[0].given, "true");
  EXPECT_THAT(fallen_back.changed_settings[0].why, HasSubstr("robust loss"));
  EXPECT_THAT(fallen_back.FullReport(), HasSubstr("[[Settings changed]]\n    setting       Given"));

  SolverOptions with_covariance = tiny;
  with_covariance.compute_covariance = true;
  const FitResult covariance = Fit(decay, {1.0, 1.0}, with_covariance);
  ASSERT_EQ(covariance.changed_settings.size(), 1u);
  EXPECT_THAT(covariance.changed_settings[0].why, HasSubstr("no covariance"));
  EXPECT_FALSE(covariance.covariance.empty());

  SolverOptions huber;
  huber.loss = LossType::kHuber;
  const FitResult sandwich = Fit(decay, {1.0, 1.0}, huber);
  ASSERT_EQ(sandwich.changed_settings.size(), 1u);
  EXPECT_EQ(sandwich.changed_settings[0].setting, "sandwich_covariance");
  EXPECT_EQ(sandwich.changed_settings[0].used, "true");
  EXPECT_TRUE(sandwich.sandwich);
}

TEST(Solver, UnusableResultsSayWhy) {
  // All points at one x: a and b of a·exp(−b x) are not separately determined.
  const FitResult singular = Fit(ExpProblem({1, 1, 1, 1}, {2, 2.1, 1.9, 2}, false), {1.0, 0.5});
  EXPECT_FALSE(singular.usable);
  EXPECT_THAT(singular.problem, HasSubstr("singular covariance"));
  const FitResult few = Fit(ExpProblem({1}, {2}, false), {1.0, 0.5});
  EXPECT_FALSE(few.usable);
  EXPECT_EQ(few.problem, "too few points: 1 for 2 free parameters");
  const FitResult exact = Fit(ExpProblem({0, 1}, {2, 1}, false), {1.0, 0.5});
  EXPECT_FALSE(exact.usable);
  EXPECT_THAT(exact.problem, HasSubstr("no degrees of freedom"));
  SolverOptions one_step;
  one_step.max_iterations = 1;
  const FitResult stopped =
      Fit(ExpProblem({0, 1, 2, 3, 4}, {5, 3, 1.1, 0.7, 0.2}, false), {100.0, 5.0}, one_step);
  EXPECT_FALSE(stopped.usable);
  EXPECT_THAT(stopped.problem, HasSubstr("did not converge"));
  const FitResult negative = Fit(ExpProblem({0, 1, 2}, {1, 2, 3}, true), {-1.0, 0.5});
  EXPECT_FALSE(negative.usable);
  EXPECT_EQ(negative.problem, "start value of a must be positive, got -1");
}

TEST(Solver, MultiStartKeepsTheBestUsableFit) {
  std::vector<double> x, y;
  for (int i = 0; i < 20; ++i) {
    x.push_back(i * 0.3);
    y.push_back(std::sin(1.7 * i * 0.3));
  }
  Observations obs;
  obs.y = y;
  const Problem wave = MakeCurveProblem(
      [x](const auto* p, int i) {
        using std::sin;
        return sin(p[0] * x[i]);
      },
      {{"w", false}}, obs);
  const FitResult r = MultiStartFit(wave, {{0.2}, {1.0}, {1.5}, {3.0}});
  ASSERT_TRUE(r.usable);
  EXPECT_NEAR(r.Value("w"), 1.7, 1e-8);
  EXPECT_EQ(r.num_starts, 4);
}

TEST(Solver, FixedParameterStaysPut) {
  std::vector<double> x, y;
  for (int i = 0; i < 8; ++i) {
    x.push_back(i);
    y.push_back(3.0 * std::exp(-0.4 * i));
  }
  SolverOptions options;
  options.fixed_params = {1};
  options.compute_covariance = false;
  const FitResult r = Fit(ExpProblem(x, y, true), {1.0, 0.5}, options);
  ASSERT_TRUE(r.usable) << r.problem;
  EXPECT_DOUBLE_EQ(r.Value("b"), 0.5);
  EXPECT_EQ(r.p, 1);
  EXPECT_TRUE(r.params[1].fixed);
}

TEST(LossType, ToStringFromString) {
  for (LossType t : {LossType::kNone, LossType::kHuber, LossType::kCauchy}) {
    LossType back;
    ASSERT_TRUE(FromString(ToString(t), &back));
    EXPECT_EQ(back, t);
  }
  LossType t;
  EXPECT_FALSE(FromString("tukey", &t));
}

}  // namespace
}  // namespace stemcut::fit
