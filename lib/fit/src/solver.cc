#include "stemcut/fit/solver.h"

#include <fmt/format.h>
#include <glog/logging.h>

#include <Eigen/Dense>
#include <cfloat>
#include <cmath>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "stemcut/core/enum_names.h"
#include "stemcut/core/number.h"

namespace stemcut::fit {
namespace {

double ToInternal(const ParameterSpec& spec, double value) {
  return spec.positive ? std::log(value) : value;
}
double ToValue(const ParameterSpec& spec, double internal) {
  return spec.positive ? std::exp(internal) : internal;
}

// Ceres logs through glog; an unusable covariance is reported in FitResult,
// so its ERROR lines on stderr would only repeat it. Fatal errors still print.
void QuietCeresLogging() {
  static std::once_flag once;
  std::call_once(once, [] { FLAGS_minloglevel = google::GLOG_FATAL; });
}

ceres::LossFunction* MakeLoss(LossType type, double scale) {
  switch (type) {
    case LossType::kNone:
      return nullptr;
    case LossType::kHuber:
      return new ceres::HuberLoss(scale);
    case LossType::kCauchy:
      return new ceres::CauchyLoss(scale);
  }
  return nullptr;
}

void FillStatistics(const Problem& problem, FitResult* r) {
  const Observations& obs = problem.observations;
  r->chi2 = 0.0;
  for (double v : r->residuals) r->chi2 += v * v;
  r->reduced_chi2 = r->dof > 0 ? r->chi2 / r->dof : kNaN;
  r->rmse = std::sqrt(r->chi2 / r->n);
  double sw = 0.0, swy = 0.0;
  for (int i = 0; i < r->n; ++i) {
    const double w = obs.weights.empty() ? 1.0 : obs.weights[i];
    sw += w * w;
    swy += w * w * obs.y[i];
  }
  const double mean = swy / sw;
  double tss = 0.0;
  for (int i = 0; i < r->n; ++i) {
    const double w = obs.weights.empty() ? 1.0 : obs.weights[i];
    tss += w * w * (obs.y[i] - mean) * (obs.y[i] - mean);
  }
  r->r2 = tss > 0.0 ? 1.0 - r->chi2 / tss : kNaN;
  const double n = r->n;
  const double k = r->p;
  const double log_term = n * std::log(std::max(r->chi2, DBL_MIN) / n);
  r->aic = log_term + 2.0 * k;
  r->bic = log_term + std::log(n) * k;
  r->aicc = (n - k - 1.0) > 0.0 ? r->aic + 2.0 * k * (k + 1.0) / (n - k - 1.0) : kInfinity;
}

// Fills r->residuals by evaluating `costs` (contiguous residual ranges) at q,
// without any loss, and checks they are finite. False, with r->problem set,
// when they are not.
bool EvaluateResiduals(const std::vector<ceres::CostFunction*>& costs, const std::vector<double>& q,
                       FitResult* r) {
  r->residuals.assign(r->n, 0.0);
  const double* blocks[] = {q.data()};
  size_t offset = 0;
  for (const ceres::CostFunction* cost : costs) {
    if (!cost->Evaluate(blocks, r->residuals.data() + offset, nullptr)) {
      r->problem = "the model could not be evaluated at the solution";
      return false;
    }
    offset += static_cast<size_t>(cost->num_residuals());
  }
  for (double v : r->residuals) {
    if (!std::isfinite(v)) {
      r->problem = "the model is not finite at the solution";
      return false;
    }
  }
  return true;
}

}  // namespace

const char* ToString(LossType loss) {
  switch (loss) {
    case LossType::kNone:
      return "none";
    case LossType::kHuber:
      return "huber";
    case LossType::kCauchy:
      return "cauchy";
  }
  return "unknown";
}

bool FromString(std::string_view name, LossType* loss) {
  return FromStringIn<LossType>({LossType::kNone, LossType::kHuber, LossType::kCauchy}, name, loss);
}

bool SolverOptions::Validate(std::string* error) const {
  if (!(loss_scale > 0.0) || !std::isfinite(loss_scale)) {
    *error = fmt::format("loss_scale must be > 0, got {}", loss_scale);
    return false;
  }
  if (max_iterations < 1) {
    *error = "max_iterations must be >= 1";
    return false;
  }
  if (!(function_tolerance >= 0.0 && parameter_tolerance >= 0.0 && gradient_tolerance >= 0.0)) {
    *error = "tolerances must be >= 0";
    return false;
  }
  if (!(min_reciprocal_condition_number > 0.0 && min_reciprocal_condition_number < 1.0)) {
    *error = "min_reciprocal_condition_number must be in (0, 1)";
    return false;
  }
  return true;
}

double FitResult::Value(std::string_view name) const {
  const int i = Index(name);
  if (i < 0) throw std::out_of_range("FitResult: no parameter " + std::string(name));
  return params[i].value;
}

int FitResult::Index(std::string_view name) const {
  for (size_t i = 0; i < params.size(); ++i) {
    if (params[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

FitResult Fit(const Problem& problem, const std::vector<double>& start,
              const SolverOptions& options) {
  QuietCeresLogging();
  FitResult r;
  const int np = problem.num_params();
  r.n = problem.num_residuals();
  r.p = np - static_cast<int>(options.fixed_params.size());
  r.dof = r.n - r.p;
  r.sigma_known = problem.observations.sigma_known;
  r.robust = options.loss != LossType::kNone;
  // TinySolver where it can serve; otherwise ceres::Solve, and the report says why.
  const char* no_small_solver = options.loss != LossType::kNone ? "TinySolver has no robust loss"
                                : !options.fixed_params.empty()
                                    ? "TinySolver cannot hold parameters fixed"
                                : options.compute_covariance ? "TinySolver gives no covariance"
                                : !problem.solve_small       ? "the problem has no TinySolver form"
                                                             : nullptr;
  const bool small_solver = options.small_solver && no_small_solver == nullptr;
  if (options.small_solver && !small_solver) {
    r.changed_settings.push_back({"small_solver", "true", "false (ceres::Solve)", no_small_solver});
  }
  // The sandwich covariance below, always for a robust loss (see there).
  const bool use_sandwich = r.robust || options.sandwich_covariance;
  if (use_sandwich && !options.sandwich_covariance && options.compute_covariance) {
    r.changed_settings.push_back({"sandwich_covariance", "false", "true",
                                  "a robust loss's covariance is the M-estimator sandwich"});
  }
  for (int j = 0; j < np; ++j) {
    ParameterEstimate e;
    e.name = problem.params[j].name;
    e.initial = j < static_cast<int>(start.size()) ? start[j] : kNaN;
    e.value = e.initial;
    for (int f : options.fixed_params) e.fixed |= (f == j);
    r.params.push_back(e);
  }

  std::string error;
  if (!options.Validate(&error)) {
    r.problem = "invalid solver options: " + error;
    return r;
  }
  if (np < 1 || np > kMaxParams) {
    r.problem = fmt::format("a problem needs 1 to {} parameters, has {}", kMaxParams, np);
    return r;
  }
  if (static_cast<int>(start.size()) != np) {
    r.problem = fmt::format("start has {} values for {} parameters", start.size(), np);
    return r;
  }
  if (r.n < r.p) {
    r.problem = fmt::format("too few points: {} for {} free parameters", r.n, r.p);
    return r;
  }
  std::vector<double> q(np);
  for (int j = 0; j < np; ++j) {
    if (!std::isfinite(start[j]) || (problem.params[j].positive && !(start[j] > 0.0))) {
      r.problem = fmt::format("start value of {} must be {}, got {}", problem.params[j].name,
                              problem.params[j].positive ? "positive" : "finite", start[j]);
      return r;
    }
    q[j] = ToInternal(problem.params[j], start[j]);
  }

  if (small_solver) {
    const SmallSolveOutcome outcome =
        problem.solve_small(&q, {options.max_iterations, options.function_tolerance,
                                 options.parameter_tolerance, options.gradient_tolerance});
    r.termination = outcome.converged ? "CONVERGENCE" : "NO_CONVERGENCE";
    r.message = "TinySolver: " + outcome.status;
    r.iterations = outcome.iterations;
    for (int j = 0; j < np; ++j) r.params[j].value = ToValue(problem.params[j], q[j]);
    std::unique_ptr<ceres::CostFunction> all(problem.make_cost(0, r.n));
    if (!EvaluateResiduals({all.get()}, q, &r)) return r;
    FillStatistics(problem, &r);
    r.loss_cost = 0.5 * r.chi2;
    if (!outcome.converged) {
      r.problem = "did not converge (" + r.message + ")";
      return r;
    }
    r.usable = true;
    return r;
  }

  ceres::Problem::Options problem_options;
  ceres::Problem ceres_problem(problem_options);
  std::vector<ceres::CostFunction*> costs;
  if (options.loss == LossType::kNone) {
    costs.push_back(problem.make_cost(0, r.n));
    ceres_problem.AddResidualBlock(costs.back(), nullptr, q.data());
  } else {
    for (int i = 0; i < r.n; ++i) {
      costs.push_back(problem.make_cost(i, 1));
      ceres_problem.AddResidualBlock(costs.back(), MakeLoss(options.loss, options.loss_scale),
                                     q.data());
    }
  }
  if (!options.fixed_params.empty()) {
    if (r.p == 0) {
      ceres_problem.SetParameterBlockConstant(q.data());
    } else {
      ceres_problem.SetManifold(q.data(), new ceres::SubsetManifold(np, options.fixed_params));
    }
  }

  ceres::Solver::Options solver_options;
  solver_options.minimizer_type = ceres::TRUST_REGION;
  solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver_options.linear_solver_type =
      options.normal_equations ? ceres::DENSE_NORMAL_CHOLESKY : ceres::DENSE_QR;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.parameter_tolerance = options.parameter_tolerance;
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  solver_options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &ceres_problem, &summary);

  r.termination = ceres::TerminationTypeToString(summary.termination_type);
  r.message = summary.message;
  r.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  r.loss_cost = summary.final_cost;
  for (int j = 0; j < np; ++j) r.params[j].value = ToValue(problem.params[j], q[j]);

  // Residuals without the robust loss.
  if (!EvaluateResiduals(costs, q, &r)) return r;
  FillStatistics(problem, &r);

  if (summary.termination_type != ceres::CONVERGENCE) {
    r.problem = fmt::format("did not converge ({}: {})", r.termination, r.message);
    return r;
  }
  if (!options.compute_covariance) {
    r.usable = true;
    return r;
  }
  if (r.dof <= 0) {
    r.problem =
        fmt::format("no degrees of freedom ({} points, {} parameters): no uncertainty", r.n, r.p);
    return r;
  }

  ceres::Covariance::Options cov_options;
  cov_options.algorithm_type = ceres::DENSE_SVD;
  cov_options.min_reciprocal_condition_number = options.min_reciprocal_condition_number;
  cov_options.null_space_rank = 0;
  cov_options.num_threads = 1;
  ceres::Covariance covariance(cov_options);
  std::vector<const double*> cov_blocks = {q.data()};
  std::vector<double> cov_q(static_cast<size_t>(np) * np, 0.0);
  if (!covariance.Compute(cov_blocks, &ceres_problem) ||
      !covariance.GetCovarianceMatrix(cov_blocks, cov_q.data())) {
    r.problem =
        "singular covariance: the data do not determine every parameter (the Jacobian is rank "
        "deficient or nearly so)";
    return r;
  }
  // With a robust loss, or when asked, the covariance is the sandwich
  // A⁻¹ B A⁻¹ · n/(n − p) of an M-estimator (Huber 1981, §7.6):
  //   A = Σ ψ'(r_i) J_iᵀ J_i,  B = Σ ψ(r_i)² J_iᵀ J_i,
  // with ψ(r) = ρ'(r²) r the loss's influence and ψ' = ρ' + 2 r² ρ'' its
  // slope (least squares: ψ = r, ψ' = 1), J the Jacobian of the raw weighted
  // residuals in the internal parameters. It needs no σ² and no scale: an
  // outlier the loss discounts adds little to B, and residual spread that
  // grows with the level is accounted for. Where A is not positive definite
  // (a redescending loss with many large residuals) the weights ρ' stand in
  // for ψ'. Otherwise: Ceres' covariance of the least-squares problem, scaled
  // by χ²/dof when σ is unknown.
  std::vector<double> cov_model = cov_q, cov_sandwich;
  if (use_sandwich || options.also_sandwich) {
    ceres::Problem::EvaluateOptions raw;
    raw.apply_loss_function = false;
    ceres::CRSMatrix crs;
    std::vector<double> residuals;
    if (!ceres_problem.Evaluate(raw, nullptr, &residuals, nullptr, &crs)) {
      r.problem = "the Jacobian could not be evaluated for the sandwich covariance";
      return r;
    }
    Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
    for (int row = 0; row < crs.num_rows; ++row) {
      for (int k = crs.rows[row]; k < crs.rows[row + 1]; ++k)
        jacobian(row, crs.cols[k]) = crs.values[k];
    }
    std::unique_ptr<ceres::LossFunction> loss(r.robust ? MakeLoss(options.loss, options.loss_scale)
                                                       : nullptr);
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(np, np), a_irls = a, b = a;
    for (int i = 0; i < crs.num_rows; ++i) {
      const double v = residuals[i];
      double rho[3] = {v * v, 1.0, 0.0};
      if (loss) loss->Evaluate(v * v, rho);
      const Eigen::MatrixXd outer = jacobian.row(i).transpose() * jacobian.row(i);
      const double psi = rho[1] * v;
      a += (rho[1] + 2.0 * v * v * rho[2]) * outer;
      a_irls += rho[1] * outer;
      b += psi * psi * outer;
    }
    Eigen::LLT<Eigen::MatrixXd> llt(a);
    if (llt.info() != Eigen::Success) llt.compute(a_irls);
    if (llt.info() != Eigen::Success) {
      r.problem = "singular sandwich covariance: the loss leaves too little weight on the data";
      return r;
    }
    const Eigen::MatrixXd a_inverse = llt.solve(Eigen::MatrixXd::Identity(np, np));
    const Eigen::MatrixXd sandwich =
        (a_inverse * b * a_inverse) * (static_cast<double>(r.n) / static_cast<double>(r.dof));
    cov_sandwich.assign(static_cast<size_t>(np) * np, 0.0);
    for (int i = 0; i < np; ++i) {
      for (int j = 0; j < np; ++j) cov_sandwich[i * np + j] = sandwich(i, j);
    }
    if (use_sandwich) {
      cov_model = cov_sandwich;
      r.sandwich = true;
    }
  }
  const double scale = r.sigma_known || r.sandwich ? 1.0 : r.chi2 / r.dof;
  std::vector<double> dp(np);
  for (int j = 0; j < np; ++j) dp[j] = problem.params[j].positive ? r.params[j].value : 1.0;
  if (!cov_sandwich.empty()) {
    r.sandwich_covariance.assign(static_cast<size_t>(np) * np, 0.0);
    for (int i = 0; i < np; ++i) {
      for (int j = 0; j < np; ++j)
        r.sandwich_covariance[i * np + j] = cov_sandwich[i * np + j] * dp[i] * dp[j];
    }
  }
  r.covariance.assign(static_cast<size_t>(np) * np, 0.0);
  r.correlation.assign(static_cast<size_t>(np) * np, 0.0);
  for (int i = 0; i < np; ++i) {
    for (int j = 0; j < np; ++j) {
      r.covariance[i * np + j] = scale * cov_model[i * np + j] * dp[i] * dp[j];
    }
  }
  for (int j = 0; j < np; ++j) {
    if (r.params[j].fixed) continue;
    const double var = r.covariance[j * np + j];
    if (!(var >= 0.0) || !std::isfinite(var)) {
      r.problem = "covariance has a negative or non-finite variance";
      return r;
    }
    r.params[j].standard_error = std::sqrt(var);
  }
  for (int i = 0; i < np; ++i) {
    for (int j = 0; j < np; ++j) {
      const double d = std::sqrt(r.covariance[i * np + i] * r.covariance[j * np + j]);
      r.correlation[i * np + j] = d > 0.0 ? r.covariance[i * np + j] / d : (i == j ? 1.0 : 0.0);
    }
  }
  r.usable = true;
  return r;
}

FitResult MultiStartFit(const Problem& problem, const std::vector<std::vector<double>>& starts,
                        const SolverOptions& options) {
  if (starts.empty()) {
    FitResult r;
    r.problem = "no start values";
    return r;
  }
  FitResult best;
  bool have_best = false;
  FitResult first;
  for (size_t s = 0; s < starts.size(); ++s) {
    FitResult r = Fit(problem, starts[s], options);
    if (s == 0) first = r;
    if (r.usable && (!have_best || r.loss_cost < best.loss_cost)) {
      best = std::move(r);
      have_best = true;
    }
  }
  FitResult& out = have_best ? best : first;
  out.num_starts = static_cast<int>(starts.size());
  return out;
}

double LossWeight(LossType loss, double loss_scale, double residual) {
  const std::unique_ptr<ceres::LossFunction> f(MakeLoss(loss, loss_scale));
  if (!f) return 1.0;
  double rho[3];
  f->Evaluate(residual * residual, rho);
  return rho[1];
}

}  // namespace stemcut::fit
