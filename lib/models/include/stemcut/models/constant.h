#pragma once

#include "stemcut/models/model.h"

namespace stemcut::models {

// No dependence on the spot diameter: the null hypothesis every peaked model
// has to beat before its optimum means anything.
struct Constant {
  static constexpr std::string_view kName = "constant";
  static constexpr std::string_view kFormula = "c_level";
  static constexpr bool kHasOptimum = false;
  static constexpr std::array<ParameterInfo, 1> kParams = {
      ParameterInfo{"c_level_mm2_s", "C_p at every spot diameter, mm^2/s"}};

  template <typename T>
  static T Evaluate(const T* p, double /*d_mm*/) {
    return p[0];
  }
};

}  // namespace stemcut::models
