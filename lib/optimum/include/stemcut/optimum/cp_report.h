// C_p fit results as versioned JSON (schema stemcut.fit/1) and as text.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "stemcut/optimum/cp_fit.h"

namespace stemcut::optimum {

inline constexpr char kFitSchema[] = "stemcut.fit/1";

// {"schema", "inputs", "options", "data", "rule", "best", "warnings",
//  "models": [{"name", "aicc", "bic", "params": {NAME: {"value", "stderr"}},
//              "optimum": {"spot_diameter_mm": {"value", "ci95": [lo, hi], ...},
//                          "pierce_constant_mm2_s": {...}}, ...}]}
nlohmann::json FitJson(const CpFitResult& result, const CpFitOptions& options,
                       const std::vector<std::string>& inputs);

// Ranking table, the best model's optimum with all three intervals, and its full report.
std::string FitText(const CpFitResult& result);

// Data flags as [{"check", "item", "detail"}], and as text lines ("" when none).
nlohmann::json FlagsJson(const std::vector<DataFlag>& flags);
std::string FlagsText(const std::vector<DataFlag>& flags);

}  // namespace stemcut::optimum
