#pragma once

#include "stemcut/models/model.h"

namespace stemcut::models {

// Rational bump 2x / (1 + x²), x = D/d_star: two parameters, fixed width.
struct Rational {
  static constexpr std::string_view kName = "rational";
  static constexpr std::string_view kFormula = "c_star * 2 (D/d_star) / (1 + (D/d_star)^2)";
  static constexpr std::array<ParameterInfo, 2> kParams = {kCStar, kDStar};

  template <typename T>
  static T Evaluate(const T* p, double d_mm) {
    const T x = d_mm / p[1];
    return p[0] * T(2.0) * x / (T(1.0) + x * x);
  }
};

}  // namespace stemcut::models
