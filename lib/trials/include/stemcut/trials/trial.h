// The trial data model: per-trial records and published summary rows.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "stemcut/core/error.h"
#include "stemcut/core/number.h"
#include "stemcut/core/vocabulary.h"

namespace stemcut {

// One laser trial on one stem.
struct Trial {
  std::string trial_id;
  std::string session;  // defaults to the experiment name when the table has no session column
  Experiment experiment = Experiment::kSpotCoarse;
  double spot_diameter_mm = 0.0;
  std::optional<double> lateral_speed_mm_s;
  double stem_diameter_mm = 0.0;
  std::optional<double> pierce_time_s;
  std::optional<double> cut_time_s;
  std::string video;
  std::string notes;
  SourceLocation where;  // the row it was read from
};

// Derived per-trial quantities (nullopt when the time they need was not measured).
struct DerivedQuantities {
  std::optional<double> pierce_velocity_mm_s;   // v_p = φ_s / t_p
  std::optional<double> pierce_constant_mm2_s;  // C_p = v_p · φ_ls
  std::optional<double> cut_velocity_mm_s;      // v_c = φ_s / t_c
};
DerivedQuantities Derive(const Trial& trial);
// All six quantities of a trial, measured and derived, indexed by Quantity.
PerQuantity<double> QuantitiesOf(const Trial& trial);

// A published summary row: means over n trials at one setting, as printed,
// with their rounding (WrittenNumber::half_unit), and sd where given.
struct SummaryRow {
  std::string session;
  Experiment experiment = Experiment::kSpotCoarse;
  double spot_diameter_mm = 0.0;
  std::optional<double> lateral_speed_mm_s;
  int n = 0;
  PerQuantity<WrittenNumber> mean;  // published means
  PerQuantity<double> sd;           // published standard deviations (`<quantity>_sd`)
  std::string notes;
  SourceLocation where;
};

// Everything read from a set of trial tables.
struct TrialSet {
  std::vector<Trial> trials;
  std::vector<SummaryRow> summaries;
  std::vector<std::string> files;  // in the order read
};

}  // namespace stemcut
