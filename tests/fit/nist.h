// Reading NIST StRD nonlinear regression files and building their models.
#pragma once

#include <string>
#include <vector>

#include "stemcut/fit/problem.h"

namespace stemcut::testing {

struct NistProblem {
  std::string name;
  std::vector<std::vector<double>> starts;  // Start 1, Start 2
  std::vector<double> certified_values;
  std::vector<double> certified_sd;
  std::vector<int> certified_digits;  // significant digits of each certified value
  std::vector<int> certified_sd_digits;
  double certified_rss = 0.0;
  std::vector<double> y, x1, x2;
};

// Parses one .dat file; throws std::runtime_error on a malformed file.
NistProblem ReadNist(const std::string& path);

// The model of the named problem as a fit::Problem (unweighted, σ unknown).
fit::Problem MakeNistFitProblem(const NistProblem& nist);

// Log relative error: −log10(|x − c| / |c|) clamped to [0, digits]
// (−log10 |x| when c = 0).
double LogRelativeError(double x, double c, int digits);

}  // namespace stemcut::testing
