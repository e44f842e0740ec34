// What a fit is asked and what it gives back: the robust losses, the solver
// options and the FitResult with its reports. No solver type appears here, so
// the layers above lib/fit (optimum, study, cli) include this and not Ceres;
// solver.h adds the Problem and the functions that solve it.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace stemcut::fit {

enum class LossType {
  kNone,    // plain least squares
  kHuber,   // quadratic within loss_scale, linear beyond
  kCauchy,  // log(1 + (r / loss_scale)²): strongly down-weights large residuals
};
const char* ToString(LossType loss);
bool FromString(std::string_view name, LossType* loss);
// The weight ρ'(r²) the loss gives a weighted residual r at this scale: 1 for
// kNone, 1 within the scale and less beyond for the robust ones.
double LossWeight(LossType loss, double loss_scale, double residual);

struct SolverOptions {
  // Robust loss applied to each residual, and the residual size (in the
  // weighted residual's units) where it departs from least squares.
  LossType loss = LossType::kNone;
  double loss_scale = 1.0;  // > 0
  // Levenberg–Marquardt iteration limit, ≥ 1.
  int max_iterations = 1000;
  // Convergence tolerances, as Ceres defines them (relative), each ≥ 0.
  double function_tolerance = 1e-15;
  double parameter_tolerance = 1e-15;
  double gradient_tolerance = 1e-15;
  // The covariance is declared singular when the Jacobian's smallest singular
  // value over its largest falls below sqrt(this), i.e. cond(J) > 1e10 by default.
  double min_reciprocal_condition_number = 1e-20;
  // Solve each Levenberg–Marquardt step by Cholesky on the normal equations
  // instead of QR: faster, but it squares the condition number, so keep QR
  // (false) wherever full accuracy matters; true suits well-posed refits.
  bool normal_equations = false;
  // Solve with Ceres' TinySolver, a lean dense Levenberg–Marquardt for small
  // problems, instead of ceres::Solve. It has no robust losses, fixed
  // parameters or covariance; when any of those is asked for, ceres::Solve is
  // used regardless. For many quick refits (the bootstrap).
  bool small_solver = false;
  // Compute the covariance (standard errors, correlations) at the optimum.
  bool compute_covariance = true;
  // The sandwich (heteroscedasticity-robust, HC1) covariance instead of the
  // model's σ² (JᵀJ)⁻¹: right when the residual spread varies from point to
  // point. Fits with a robust loss always use the M-estimator sandwich.
  bool sandwich_covariance = false;
  // Also compute the sandwich covariance beside the one used for the
  // standard errors (FitResult::sandwich_covariance), for a caller that
  // wants both: an interval that holds whether or not the spread varies.
  bool also_sandwich = false;
  // Parameters held at their start value (profile likelihood), by index.
  std::vector<int> fixed_params;

  bool Validate(std::string* error) const;
};

// A setting a fit was given and did not use as given, with the value it
// used instead and why: the Given and Used columns of Ceres'
// Summary::FullReport, kept only for the settings that differ.
struct SettingChange {
  std::string setting;  // the option's name, e.g. "small_solver"
  std::string given;
  std::string used;
  std::string why;  // one phrase
};
// The changes as a table (setting, Given, Used, why) under `title`, or ""
// when there are none.
std::string GivenUsedReport(const std::vector<SettingChange>& changes, std::string_view title);

// A 95% interval whose bounds may be missing, each with the reason.
struct Interval {
  std::optional<double> lo;
  std::optional<double> hi;
  std::string note;  // why a bound is missing ("unbounded above", "too few bootstrap fits")
};

struct ParameterEstimate {
  std::string name;
  double value = 0.0;
  double initial = 0.0;
  std::optional<double> standard_error;  // nullopt when the covariance is unavailable
  bool fixed = false;
};

struct FitResult {
  // Usable: converged and, when asked for, a non-singular covariance. When not,
  // `problem` says why, and the numbers below must not be used as estimates.
  bool usable = false;
  std::string problem;

  std::string termination;  // CONVERGENCE, NO_CONVERGENCE, FAILURE, ...
  std::string message;      // the solver's own message
  int iterations = 0;
  int num_starts = 1;  // starts tried (MultiStartFit)

  int n = 0;                  // residuals
  int p = 0;                  // free parameters
  int dof = 0;                // n − p
  double chi2 = 0.0;          // Σ r_i², weighted, without the robust loss
  double reduced_chi2 = 0.0;  // chi2 / dof
  double rmse = 0.0;          // sqrt(chi2 / n)
  double r2 = 0.0;            // 1 − chi2 / Σ w_i² (y_i − ȳ_w)²
  // Information criteria as lmfit defines them: aic = n ln(chi2/n) + 2p,
  // bic = n ln(chi2/n) + p ln n, aicc = aic + 2p(p+1)/(n−p−1).
  double aic = 0.0;
  double aicc = 0.0;
  double bic = 0.0;
  double loss_cost = 0.0;  // the objective actually minimised, ½ Σ ρ(r_i²)

  bool sigma_known = false;  // stderr from the covariance as is (true) or scaled by chi2/dof
  bool robust = false;       // fitted with a robust loss
  bool sandwich = false;     // covariance from the sandwich A⁻¹ B A⁻¹ (robust losses always)
  // The SolverOptions this fit did not use as given (small_solver where
  // TinySolver cannot serve, sandwich_covariance under a robust loss).
  std::vector<SettingChange> changed_settings;
  // How the standard errors were scaled, one phrase for reports.
  std::string StderrBasis() const;
  std::vector<ParameterEstimate> params;
  // Covariance and correlation of the parameter values (p, not ln p), row-major p × p.
  std::vector<double> covariance;
  std::vector<double> correlation;
  // The sandwich covariance in the same layout, when computed (the fit's own
  // covariance is one, or SolverOptions::also_sandwich); else empty.
  std::vector<double> sandwich_covariance;
  std::vector<double> residuals;  // weighted residuals at the optimum

  double Value(std::string_view name) const;  // throws std::out_of_range for an unknown name
  int Index(std::string_view name) const;     // −1 when unknown
  double Covariance(int i, int j) const { return covariance[i * params.size() + j]; }

  // One line: termination, n, p, chi2, AICc, parameter values ± stderr.
  std::string BriefReport() const;
  // A report like lmfit's fit_report: statistics, each parameter as value ±
  // stderr (percent) with its initial value, correlations above 0.1, and
  // the changed settings with their Given and Used values.
  std::string FullReport() const;
};

}  // namespace stemcut::fit
