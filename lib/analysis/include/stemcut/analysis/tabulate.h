// Tabulation: per-trial derived quantities and per-setting summaries.
//
// Per-trial rows are grouped by (experiment, session, spot diameter, lateral
// speed), in order of first appearance, and each quantity is summarised as n,
// mean, sd and a Student-t 95% CI. Published summary rows are passed through
// and their derived columns recomputed from the published measured means
// (v_p = φ̄_s / t̄_p, C_p = φ_ls · φ̄_s / t̄_p, v_c = φ̄_s / t̄_c). Because the
// means are rounded, the recomputed value is an interval: interval arithmetic
// over each mean ± half a unit in its last printed digit. A published value
// "agrees" when its own rounding interval overlaps that one. It need not: the
// paper's C_p is the mean of per-trial products, not the product of means.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "stemcut/stats/descriptive.h"
#include "stemcut/trials/trial.h"

namespace stemcut {

struct RecomputedValue {
  double value = 0.0;  // from the published means as printed
  double lo = 0.0;     // range given the rounding of those means
  double hi = 0.0;
  std::optional<bool> agrees;  // nullopt when the table does not publish this quantity
};

struct TabulateRow {
  std::string session;
  Experiment experiment = Experiment::kSpotCoarse;
  double spot_diameter_mm = 0.0;
  std::optional<double> lateral_speed_mm_s;
  int n = 0;               // trials in the group (or the published n)
  bool published = false;  // from a summary row rather than per-trial data
  PerQuantity<stats::SampleSummary> stats;
  PerQuantity<RecomputedValue> recomputed;    // published rows, derived quantities only
  PerQuantity<WrittenNumber> published_mean;  // published rows: the means as printed
  std::string notes;
  SourceLocation where;  // first row of the group
};

struct PerTrialRow {
  const Trial* trial = nullptr;
  PerQuantity<double> quantities;
};

struct TabulateResult {
  std::vector<TabulateRow> rows;
  std::vector<PerTrialRow> per_trial;
  // One line per published value that disagrees with its recomputation.
  std::vector<std::string> flags;

  // The value to use for a quantity of a row: its mean, else (published rows)
  // the value recomputed from the published means.
  std::optional<double> Value(const TabulateRow& row, Quantity q) const;
};

// `set` must outlive the result (per_trial rows point into it).
TabulateResult Tabulate(const TrialSet& set);

}  // namespace stemcut
