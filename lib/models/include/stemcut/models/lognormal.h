#pragma once

#include <cmath>

#include "stemcut/models/model.h"

namespace stemcut::models {

// Log-normal bump: symmetric in ln D around d_star, log-width s.
struct Lognormal {
  static constexpr std::string_view kName = "lognormal";
  static constexpr std::string_view kFormula = "c_star * exp(-ln(D/d_star)^2 / (2 s^2))";
  static constexpr std::array<ParameterInfo, 3> kParams = {
      kCStar, kDStar, ParameterInfo{"s", "width in ln(D), dimensionless"}};

  template <typename T>
  static T Evaluate(const T* p, double d_mm) {
    using std::exp;
    using std::log;
    // ln(D/d*) as ln D − ln d*: the data term stays a plain double.
    const T u = std::log(d_mm) - log(p[1]);
    return p[0] * exp(-(u * u) / (T(2.0) * p[2] * p[2]));
  }
};

}  // namespace stemcut::models
