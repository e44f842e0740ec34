// Where to test next: the spot diameters, and how many trials at each, that
// shrink the quoted D* interval most, from the expected information of the
// next trials under the current fit.
//
// For each candidate design (all N new trials at one spot diameter, half at
// each of two, or spread evenly over every candidate), K studies are
// simulated: the data as they are plus N new trials drawn from the best
// model's curve with the data's own scatter (multiplicative, mean-preserving:
// timing noise is a fraction of the time), each refitted with the same options. A
// design's score is the median width of the quoted 95% D* interval
// (QuotedOptimum) over its K refits. Every design sees the same random
// draws (common random numbers), so designs compare simulation for
// simulation. Summary-row data gain one new row per spot (the simulated
// trials' mean, with sd/√n when the rows publish sd).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "stemcut/optimum/cp_fit.h"

namespace stemcut::optimum {

struct PlanOptions {
  // Spot diameters the optics can make, mm; empty = the tested ones and the
  // geometric midpoints between neighbours.
  std::vector<double> candidate_spots_mm;
  int trials = 10;       // new trials to place, 2–1000
  int simulations = 40;  // simulated studies per design, 5–10000
  uint64_t seed = 1;     // of the simulated trials
  std::string session;   // the session the new trials belong to ("" = the first)

  bool Validate(std::string* error) const;
};

struct PlannedDesign {
  std::string name;                           // "all at 0.6 mm", "half at 0.5 and 0.9 mm", "even"
  std::vector<std::pair<double, int>> spots;  // spot diameter (mm), trials there
  std::optional<double> median_width_mm;      // of the quoted 95% D* interval, over the refits
  double quoted_share = 0.0;                  // refits that quoted an optimum
};

struct Plan {
  std::string model;                       // the best model the trials are drawn from
  double d_star_mm = 0.0;                  // its D*
  double relative_scatter = 0.0;           // sd of ln C_p per trial, as drawn
  std::optional<double> current_width_mm;  // the quoted interval's width now
  std::vector<PlannedDesign> designs;      // best first; "even" always among them
  int trials = 0, simulations = 0;
  std::string session;
};

// Throws InputError when the fit gives no optimum to plan around (its
// reason), or the options are invalid.
Plan PlanNextTrials(const CpData& data, const CpFitOptions& fit_options,
                    const PlanOptions& options);

// The per-trial CSV template of a design: one row per planned trial, the
// stem diameter and pierce time left for the lab to fill in.
std::string PlanTemplateCsv(const PlannedDesign& design, const std::string& session);

}  // namespace stemcut::optimum
