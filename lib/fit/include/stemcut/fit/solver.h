// Solving a Problem and describing the result.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "stemcut/fit/problem.h"
#include "stemcut/fit/result.h"

namespace stemcut::fit {

// Fits from one start (parameter values p, not ln p).
FitResult Fit(const Problem& problem, const std::vector<double>& start,
              const SolverOptions& options = {});

// Fits from every start and returns the usable fit with the lowest χ² (ties:
// the earliest start), or, when none is usable, the first start's result.
FitResult MultiStartFit(const Problem& problem, const std::vector<std::vector<double>>& starts,
                        const SolverOptions& options = {});

}  // namespace stemcut::fit
