// C_p(D) models: the stem pierce constant as a function of spot diameter.
//
// Every model is written with the optimum spot diameter d_star_mm and the peak
// c_star_mm2_s as its first two parameters, so a fit's covariance gives their
// uncertainty directly. A model is a struct with
//   kName, kFormula, kParams (name and meaning of each parameter) and
//   template <typename T> static T Evaluate(const T* params, double d_mm),
// templated so automatic differentiation (ceres::Jet) can evaluate it.
// Parameters are positive unless their ParameterInfo says otherwise. Adding a
// model: one header like lognormal.h and one entry in all_models.h.
//
// Beside the peaked models the library holds reference models without an
// optimum (constant, power law; kHasOptimum = false): the fit ranks them with
// the peaked ones, and an optimum is reported only when a peaked model wins.
#pragma once

#include <array>
#include <span>
#include <string>
#include <string_view>

namespace stemcut::models {

struct ParameterInfo {
  std::string_view name;     // e.g. "d_star_mm"
  std::string_view meaning;  // one line for reports
  bool positive = true;      // fitted in log space (value > 0)
};

inline constexpr ParameterInfo kCStar{"c_star_mm2_s", "peak stem pierce constant, mm^2/s"};
inline constexpr ParameterInfo kDStar{"d_star_mm", "spot diameter of the peak, mm"};

// The name of a parameter fitted once per session in a joint fit, as fit
// JSON writes it and tune reads it back: "c_star_mm2_s[paper_fine]".
inline std::string SessionParameterName(std::string_view parameter, std::string_view session) {
  std::string name(parameter);
  name += '[';
  name += session;
  name += ']';
  return name;
}

// A model seen at run time, without templates.
struct ModelInfo {
  std::string_view name;
  std::string_view formula;
  std::span<const ParameterInfo> params;
  double (*evaluate)(const double* params, double spot_diameter_mm);
  // False for the reference models (constant, power law): no peak, no D*.
  bool has_optimum = true;

  int num_params() const { return static_cast<int>(params.size()); }
  // Index of a parameter by name, or -1.
  int ParamIndex(std::string_view param_name) const;
};

inline constexpr int kCStarIndex = 0;
inline constexpr int kDStarIndex = 1;

}  // namespace stemcut::models
