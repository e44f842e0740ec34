// The fitting core: weighted nonlinear least squares over Ceres.
//
// A Problem is a set of N residuals r_i(p) = w_i · (y_i − f_i(p)) over p named
// parameters. Parameters marked positive are fitted as q = ln p, so they stay
// positive without bounds; reported values, standard errors and covariances
// are always of p. Without a robust loss all N residuals live in one Ceres
// residual block (the fastest layout for small dense problems); with one, each
// residual is its own block, because Ceres applies a loss to a block's squared
// norm as a whole. Derivatives come from automatic differentiation.
//
// Build a Problem from a templated curve with MakeCurveProblem:
//
//   struct Curve {
//     template <typename T> T operator()(const T* p, int i) const;  // f_i(p)
//   };
#pragma once

#include <ceres/ceres.h>
#include <ceres/dynamic_autodiff_cost_function.h>
#include <ceres/tiny_solver.h>
#include <ceres/tiny_solver_autodiff_function.h>

#include <array>
#include <cmath>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace stemcut::fit {

inline constexpr int kMaxParams = 16;  // compile-time bound for fixed-size autodiff

struct ParameterSpec {
  std::string name;
  bool positive = false;  // fitted in log space; value must stay > 0
};

// The data side of a problem: responses and their weights.
struct Observations {
  std::vector<double> y;
  // Per-point weights w_i = 1 / σ_i. Empty: all 1 (unweighted).
  std::vector<double> weights;
  // True when the weights are 1/σ with σ the known standard deviations of y,
  // so χ² has its absolute meaning and the covariance is not rescaled. False
  // when σ is unknown (weights empty or only relative): the covariance is then
  // scaled by the residual variance χ²/(N − p), as lmfit and scipy do.
  bool sigma_known = false;
};

// Outcome of a solve with Ceres' TinySolver (see SolverOptions::small_solver).
struct SmallSolveOutcome {
  bool converged = false;
  int iterations = 0;
  std::string status;
};

// Tolerances handed to the small solver.
struct SmallSolveTolerances {
  int max_iterations = 100;
  double function_tolerance = 1e-10;
  double parameter_tolerance = 1e-10;
  double gradient_tolerance = 1e-12;
};

struct Problem {
  std::vector<ParameterSpec> params;
  Observations observations;
  // Creates a Ceres cost for residuals [first, first + count) over the
  // internal parameters q (one parameter block). The caller owns the result.
  std::function<ceres::CostFunction*(int first, int count)> make_cost;
  // Runs Ceres' TinySolver (dense Levenberg–Marquardt without robust losses)
  // on all residuals, updating the internal parameters q in place.
  std::function<SmallSolveOutcome(std::vector<double>* q, const SmallSolveTolerances&)> solve_small;

  int num_params() const { return static_cast<int>(params.size()); }
  int num_residuals() const { return static_cast<int>(observations.y.size()); }
};

namespace internal {

// Residual functor: q → p (exp for positive parameters) → w_i (y_i − f_i(p)).
template <typename Curve>
struct CurveResiduals {
  Curve curve;
  std::shared_ptr<const Observations> obs;
  std::array<bool, kMaxParams> positive{};
  int num_params = 0;
  int first = 0;  // residuals [first, first + count)
  int count = 0;

  int NumResiduals() const { return count; }

  template <typename T>
  bool operator()(const T* q, T* residuals) const {
    using std::exp;
    std::array<T, kMaxParams> p;
    for (int j = 0; j < num_params; ++j) p[j] = positive[j] ? exp(q[j]) : q[j];
    for (int k = 0; k < count; ++k) {
      const int i = first + k;
      const double w = obs->weights.empty() ? 1.0 : obs->weights[i];
      residuals[k] = T(w) * (T(obs->y[i]) - curve(p.data(), i));
    }
    return true;
  }
};

template <typename Functor, int P>
ceres::CostFunction* MakeFixed(const Functor& f, int num_residuals) {
  return new ceres::AutoDiffCostFunction<Functor, ceres::DYNAMIC, P>(new Functor(f), num_residuals);
}

template <typename Functor, int P>
SmallSolveOutcome SolveSmallFixed(const Functor& f, std::vector<double>* q,
                                  const SmallSolveTolerances& tolerances) {
  using Function = ceres::TinySolverAutoDiffFunction<Functor, Eigen::Dynamic, P>;
  Function function(f);
  ceres::TinySolver<Function> solver;
  solver.options.max_num_iterations = tolerances.max_iterations;
  solver.options.function_tolerance = tolerances.function_tolerance;
  solver.options.parameter_tolerance = tolerances.parameter_tolerance;
  solver.options.gradient_tolerance = tolerances.gradient_tolerance;
  Eigen::Matrix<double, P, 1> x = Eigen::Map<const Eigen::Matrix<double, P, 1>>(q->data());
  const auto& summary = solver.Solve(function, &x);
  for (int j = 0; j < P; ++j) (*q)[j] = x[j];
  SmallSolveOutcome out;
  out.iterations = summary.iterations;
  using Solver = ceres::TinySolver<Function>;
  switch (summary.status) {
    case Solver::GRADIENT_TOO_SMALL:
      out.status = "gradient too small";
      break;
    case Solver::RELATIVE_STEP_SIZE_TOO_SMALL:
      out.status = "relative step size too small";
      break;
    case Solver::COST_TOO_SMALL:
      out.status = "cost too small";
      break;
    case Solver::COST_CHANGE_TOO_SMALL:
      out.status = "cost change too small";
      break;
    default:
      out.status = "hit the iteration limit";
      break;
  }
  out.converged = summary.status != Solver::HIT_MAX_ITERATIONS && x.allFinite();
  return out;
}

}  // namespace internal

namespace internal {

// A dynamic-size fallback for problems with more parameters than the
// fixed-size dispatch covers.
template <typename Functor>
struct DynamicAdapter {
  Functor f;
  template <typename T>
  bool operator()(T const* const* q, T* residuals) const {
    return f(q[0], residuals);
  }
};

template <typename Curve>
CurveResiduals<Curve> MakeFunctor(Curve curve, const Problem& problem, Observations obs) {
  CurveResiduals<Curve> functor{std::move(curve),
                                std::make_shared<const Observations>(std::move(obs))};
  functor.num_params = problem.num_params();
  for (int j = 0; j < functor.num_params; ++j) functor.positive[j] = problem.params[j].positive;
  return functor;
}

}  // namespace internal

// A Problem fitting y_i ≈ curve(p, i) with exactly P parameters known at
// compile time (one instantiation of the autodiff code per curve).
template <int P, typename Curve>
Problem MakeCurveProblemFixed(Curve curve, std::vector<ParameterSpec> params, Observations obs) {
  static_assert(P >= 1 && P <= kMaxParams);
  Problem problem;
  problem.params = std::move(params);
  problem.observations = obs;
  if (problem.num_params() != P) {
    throw std::logic_error("MakeCurveProblemFixed: parameter count does not match P");
  }
  const auto functor = internal::MakeFunctor(std::move(curve), problem, std::move(obs));
  problem.make_cost = [functor](int first, int count) {
    auto part = functor;
    part.first = first;
    part.count = count;
    return internal::MakeFixed<decltype(part), P>(part, count);
  };
  problem.solve_small = [functor, n = problem.num_residuals()](
                            std::vector<double>* q, const SmallSolveTolerances& tolerances) {
    auto all = functor;
    all.first = 0;
    all.count = n;
    return internal::SolveSmallFixed<decltype(all), P>(all, q, tolerances);
  };
  return problem;
}

// Fixed-size autodiff is dispatched at run time for up to this many
// parameters; larger problems use dynamic-size autodiff and ceres::Solve only.
inline constexpr int kMaxDispatchedParams = 8;

// A Problem fitting y_i ≈ curve(p, i); the parameter count is known only at
// run time (joint fits with one level per session). Requires 1 ≤ params.size()
// ≤ kMaxParams and weights empty or of y's size.
template <typename Curve>
Problem MakeCurveProblem(Curve curve, std::vector<ParameterSpec> params, Observations obs) {
  const int n = static_cast<int>(params.size());
  Problem problem;
  [&]<int... I>(std::integer_sequence<int, I...>) {
    ((n == I + 1 ? (problem = MakeCurveProblemFixed<I + 1>(curve, params, obs), true) : false) ||
     ...);
  }
  (std::make_integer_sequence<int, kMaxDispatchedParams>{});
  if (problem.make_cost) return problem;
  problem.params = std::move(params);
  problem.observations = obs;
  const auto functor = internal::MakeFunctor(std::move(curve), problem, std::move(obs));
  problem.make_cost = [functor, n](int first, int count) {
    auto part = functor;
    part.first = first;
    part.count = count;
    auto* cost =
        new ceres::DynamicAutoDiffCostFunction<internal::DynamicAdapter<decltype(part)>, 4>(
            new internal::DynamicAdapter<decltype(part)>{part});
    cost->AddParameterBlock(n);
    cost->SetNumResiduals(count);
    return static_cast<ceres::CostFunction*>(cost);
  };
  return problem;
}

}  // namespace stemcut::fit
