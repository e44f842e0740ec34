#pragma once

#include <cmath>

#include "stemcut/models/model.h"

namespace stemcut::models {

// Blow-off (ablation threshold) model. With Beer–Lambert absorption the depth
// ablated per pulse grows as ln(F / F_th) with fluence F ∝ 1/D², so the area
// etched per second behaves as x (1 + ln(1/x)), x = D/d_star, and vanishes
// once the fluence falls below threshold (clamped at 0, reached at x = e).
struct Blowoff {
  static constexpr std::string_view kName = "blowoff";
  static constexpr std::string_view kFormula = "max(0, c_star * (D/d_star) * (1 + ln(d_star/D)))";
  static constexpr std::array<ParameterInfo, 2> kParams = {kCStar, kDStar};

  template <typename T>
  static T Evaluate(const T* p, double d_mm) {
    using std::log;
    const T x = d_mm / p[1];
    const T value = p[0] * x * (1.0 - (std::log(d_mm) - log(p[1])));
    if (value < T(0.0)) return T(0.0);
    return value;
  }
};

}  // namespace stemcut::models
