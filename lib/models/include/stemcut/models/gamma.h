#pragma once

#include <cmath>

#include "stemcut/models/model.h"

namespace stemcut::models {

// Gamma-shaped bump: rises as D^n, decays exponentially; peak at d_star.
struct Gamma {
  static constexpr std::string_view kName = "gamma";
  static constexpr std::string_view kFormula = "c_star * (D/d_star)^n * exp(n (1 - D/d_star))";
  static constexpr std::array<ParameterInfo, 3> kParams = {
      kCStar, kDStar, ParameterInfo{"n", "shape exponent, dimensionless"}};

  template <typename T>
  static T Evaluate(const T* p, double d_mm) {
    using std::exp;
    using std::log;
    const T x = d_mm / p[1];
    // x^n written as exp(n ln x) so it stays differentiable in n.
    return p[0] * exp(p[2] * (std::log(d_mm) - log(p[1]) + 1.0 - x));
  }
};

}  // namespace stemcut::models
