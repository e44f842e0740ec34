#pragma once

#include <cmath>

#include "stemcut/models/model.h"

namespace stemcut::models {

// Monotone in ln D (rising for b > 0, falling for b < 0, flat at b = 0): the
// alternative to a peak when the tested range sits on one side of it.
struct PowerLaw {
  static constexpr std::string_view kName = "power";
  static constexpr std::string_view kFormula = "c_1mm * D^b";
  static constexpr bool kHasOptimum = false;
  static constexpr std::array<ParameterInfo, 2> kParams = {
      ParameterInfo{"c_1mm_mm2_s", "C_p extrapolated to D = 1 mm, mm^2/s"},
      ParameterInfo{"b", "exponent: the slope of ln C_p against ln D, dimensionless", false}};

  template <typename T>
  static T Evaluate(const T* p, double d_mm) {
    using std::exp;
    // D^b as exp(b ln D), differentiable in b of either sign.
    return p[0] * exp(p[1] * std::log(d_mm));
  }
};

}  // namespace stemcut::models
