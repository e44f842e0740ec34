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

// The profile-likelihood 95% interval of parameter j, a positive parameter
// of the fit `best` of `problem` (fitted with `options`): every value of θ_j
// whose profile objective S(θ_j) (the others refitted, ½S = the loss cost)
// stays within the threshold, S_min + χ²(0.95; 1) when the spread is known,
// S_min · (1 + t²(0.975; dof) / dof) when it is estimated (the F-test form
// of Bates & Watts). Walks outwards in ln θ_j from the estimate with growing
// steps until S crosses, then bisects the crossing; a bound more than a
// factor of 1000 away, or one a profile fit could not reach, is missing,
// with the reason in `note`.
Interval ProfileInterval(const Problem& problem, const FitResult& best, int j,
                         const SolverOptions& options, bool sigma_known);

}  // namespace stemcut::fit
