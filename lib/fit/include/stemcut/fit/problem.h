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

#include <array>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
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

struct Problem {
  std::vector<ParameterSpec> params;
  Observations observations;
  // Creates a Ceres cost for residuals [first, first + count) over the
  // internal parameters q (one parameter block). The caller owns the result.
  std::function<ceres::CostFunction*(int first, int count)> make_cost;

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

template <typename Functor, int... P>
ceres::CostFunction* MakeSized(const Functor& f, int num_params, int num_residuals,
                               std::integer_sequence<int, P...>) {
  ceres::CostFunction* cost = nullptr;
  ((num_params == P + 1 ? (cost = MakeFixed<Functor, P + 1>(f, num_residuals), true) : false) ||
   ...);
  return cost;
}

}  // namespace internal

// A Problem fitting y_i ≈ curve(p, i). Requires 1 ≤ params.size() ≤ kMaxParams
// and weights empty or of y's size.
template <typename Curve>
Problem MakeCurveProblem(Curve curve, std::vector<ParameterSpec> params, Observations obs) {
  Problem problem;
  problem.params = std::move(params);
  problem.observations = obs;
  internal::CurveResiduals<Curve> functor{std::move(curve),
                                          std::make_shared<const Observations>(std::move(obs))};
  functor.num_params = problem.num_params();
  for (int j = 0; j < functor.num_params; ++j) functor.positive[j] = problem.params[j].positive;
  const int num_params = problem.num_params();
  problem.make_cost = [functor, num_params](int first, int count) {
    auto part = functor;
    part.first = first;
    part.count = count;
    return internal::MakeSized(part, num_params, count,
                               std::make_integer_sequence<int, kMaxParams>{});
  };
  return problem;
}

}  // namespace stemcut::fit
