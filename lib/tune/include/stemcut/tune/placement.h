// Choosing the lens-to-stem distance L that keeps C_p high despite the
// tolerances.
//
// For a distance L the spot on the stem ranges over [D_lo(L), D_hi(L)] as the
// focal length varies within its tolerance and the stem sits anywhere across
// the groove (optics.h). Every C_p(D) model is unimodal, so the worst C_p
// over that box is exactly min(C_p(D_lo), C_p(D_hi)): a unimodal function's
// minimum on an interval lies at an end. The robust placement maximises that
// worst case over the mechanical range of L (or, optionally, its expectation
// over the fit's bootstrap curves). The outer problem is solved with NLopt:
// the global DIRECT-L algorithm (GN_DIRECT_L) over [L_min, L_max], then a
// local Subplex polish (LN_SBPLX) from its best point, both to an absolute
// tolerance in L of xtol_mm. The side of focus follows from L: L < f puts the
// stem before the focus, L > f beyond it.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "stemcut/tune/optics.h"

namespace stemcut::tune {

// C_p(D) of one curve.
using CpCurve = std::function<double(double spot_diameter_mm)>;

enum class PlacementObjective {
  kWorstCase,          // maximise min over the tolerance box of C_p
  kExpectedWorstCase,  // maximise the mean over bootstrap curves of that worst case
};
const char* ToString(PlacementObjective objective);
bool FromString(std::string_view name, PlacementObjective* objective);

struct PlacementOptions {
  PlacementObjective objective = PlacementObjective::kWorstCase;
  double xtol_mm = 1e-4;             // absolute tolerance on L, > 0
  int global_max_evaluations = 400;  // DIRECT-L budget, ≥ 10
  int local_max_evaluations = 200;   // Subplex budget, ≥ 10

  bool Validate(std::string* error) const;
};

struct Placement {
  double lens_distance_mm = 0.0;
  bool beyond_focus = true;              // L > f
  double nominal_spot_mm = 0.0;          // at nominal f, stem centred
  SpotRange spot_range;                  // over the tolerance box
  double worst_cp_mm2_s = 0.0;           // min C_p over the box
  double nominal_cp_mm2_s = 0.0;         // C_p at the nominal spot
  double expected_worst_cp_mm2_s = 0.0;  // mean over bootstrap curves (when given)
};

struct PlacementResult {
  Placement nominal;  // D(L) = D* at nominal f and centred stem
  Placement robust;
  bool nominal_in_range = true;  // false when no f ± z(D*) lies in the mechanical range
  std::string algorithm;         // NLopt algorithms and tolerances used
  int evaluations = 0;
};

// `curve` is the fitted C_p(D); `bootstrap` its bootstrap curves (needed for
// kExpectedWorstCase). `d_star_mm` is the fitted optimum.
PlacementResult PlaceLens(const OpticsConfig& config, const CpCurve& curve, double d_star_mm,
                          const std::vector<CpCurve>& bootstrap, const PlacementOptions& options);

// The same objective, for tests and plots.
double PlacementObjectiveValue(const OpticsConfig& config, const CpCurve& curve,
                               const std::vector<CpCurve>& bootstrap, PlacementObjective objective,
                               double lens_distance_mm);

}  // namespace stemcut::tune
