#include "stemcut/tune/placement.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlopt.hpp>

#include "stemcut/core/enum_names.h"
#include "stemcut/core/error.h"

namespace stemcut::tune {
namespace {

double WorstCase(const CpCurve& curve, const SpotRange& range) {
  return std::min(curve(range.lo_mm), curve(range.hi_mm));
}

Placement Describe(const OpticsConfig& config, const CpCurve& curve,
                   const std::vector<CpCurve>& bootstrap, double lens_distance_mm) {
  Placement p;
  p.lens_distance_mm = lens_distance_mm;
  p.beyond_focus = lens_distance_mm > config.lens.focal_length_mm;
  p.nominal_spot_mm = SpotDiameter(config.laser, config.lens.focal_length_mm, lens_distance_mm);
  p.spot_range = SpotRangeOverTolerance(config, lens_distance_mm);
  p.worst_cp_mm2_s = WorstCase(curve, p.spot_range);
  p.nominal_cp_mm2_s = curve(p.nominal_spot_mm);
  if (!bootstrap.empty()) {
    double sum = 0.0;
    for (const CpCurve& c : bootstrap) sum += WorstCase(c, p.spot_range);
    p.expected_worst_cp_mm2_s = sum / static_cast<double>(bootstrap.size());
  }
  return p;
}

struct ObjectiveData {
  const OpticsConfig* config;
  const CpCurve* curve;
  const std::vector<CpCurve>* bootstrap;
  PlacementObjective objective;
  int evaluations = 0;
};

double NloptObjective(const std::vector<double>& x, std::vector<double>& /*grad*/, void* data) {
  auto* d = static_cast<ObjectiveData*>(data);
  ++d->evaluations;
  return PlacementObjectiveValue(*d->config, *d->curve, *d->bootstrap, d->objective, x[0]);
}

// One NLopt run maximising the placement objective over [lo, hi] from *x.
// Round-off stops are normal near a flat optimum; the best point is kept.
double Maximise(nlopt::algorithm algorithm, double lo, double hi, double xtol, int max_evaluations,
                double initial_step, ObjectiveData* data, std::vector<double>* x) {
  nlopt::opt opt(algorithm, 1);
  opt.set_lower_bounds({lo});
  opt.set_upper_bounds({hi});
  opt.set_max_objective(&NloptObjective, data);
  opt.set_xtol_abs(xtol);
  opt.set_maxeval(max_evaluations);
  if (initial_step > 0.0) opt.set_initial_step(initial_step);
  double value = 0.0;
  try {
    opt.optimize(*x, value);
  } catch (const nlopt::roundoff_limited&) {
    value = PlacementObjectiveValue(*data->config, *data->curve, *data->bootstrap, data->objective,
                                    (*x)[0]);
  }
  return value;
}

}  // namespace

const char* ToString(PlacementObjective objective) {
  return objective == PlacementObjective::kWorstCase ? "worst_case" : "expected_worst_case";
}

bool FromString(std::string_view name, PlacementObjective* objective) {
  return FromStringIn<PlacementObjective>(
      {PlacementObjective::kWorstCase, PlacementObjective::kExpectedWorstCase}, name, objective);
}

bool PlacementOptions::Validate(std::string* error) const {
  if (!(xtol_mm > 0.0)) {
    *error = "xtol_mm must be > 0";
    return false;
  }
  if (global_max_evaluations < 10 || local_max_evaluations < 10) {
    *error = "evaluation budgets must be >= 10";
    return false;
  }
  return true;
}

double PlacementObjectiveValue(const OpticsConfig& config, const CpCurve& curve,
                               const std::vector<CpCurve>& bootstrap, PlacementObjective objective,
                               double lens_distance_mm) {
  const SpotRange range = SpotRangeOverTolerance(config, lens_distance_mm);
  if (objective == PlacementObjective::kWorstCase || bootstrap.empty()) {
    return WorstCase(curve, range);
  }
  double sum = 0.0;
  for (const CpCurve& c : bootstrap) sum += WorstCase(c, range);
  return sum / static_cast<double>(bootstrap.size());
}

PlacementResult PlaceLens(const OpticsConfig& config, const CpCurve& curve, double d_star_mm,
                          const std::vector<CpCurve>& bootstrap, const PlacementOptions& options) {
  std::string error;
  if (!config.Validate(&error) || !options.Validate(&error)) throw InputError(error);
  if (options.objective == PlacementObjective::kExpectedWorstCase && bootstrap.empty()) {
    throw InputError(
        "the expected_worst_case objective needs the fit's bootstrap curves (fit with --bootstrap "
        "N)");
  }
  PlacementResult result;
  const double lo = config.placement.lens_distance_min_mm;
  const double hi = config.placement.lens_distance_max_mm;

  // Nominal: D(L) = D* at nominal f with the stem centred, on either side of
  // the focus; of the candidates inside the range, the one with the better
  // worst case.
  const GaussianBeam beam(config.laser, config.lens.focal_length_mm);
  const auto z = beam.DefocusFor(d_star_mm);
  std::vector<double> candidates;
  if (z) {
    for (double L : {config.lens.focal_length_mm - *z, config.lens.focal_length_mm + *z}) {
      if (L >= lo && L <= hi) candidates.push_back(L);
    }
  }
  if (candidates.empty()) {
    result.nominal_in_range = false;
    candidates.push_back(z ? std::clamp(config.lens.focal_length_mm + *z, lo, hi)
                           : std::clamp(config.lens.focal_length_mm, lo, hi));
  }
  Placement best_nominal;
  bool have = false;
  for (double L : candidates) {
    Placement p = Describe(config, curve, bootstrap, L);
    if (!have || p.worst_cp_mm2_s > best_nominal.worst_cp_mm2_s) {
      best_nominal = p;
      have = true;
    }
  }
  result.nominal = best_nominal;

  // Robust: global DIRECT-L, then a local Subplex polish.
  ObjectiveData data{&config, &curve, &bootstrap, options.objective};
  std::vector<double> x = {0.5 * (lo + hi)};
  double value = Maximise(nlopt::GN_DIRECT_L, lo, hi, options.xtol_mm,
                          options.global_max_evaluations, 0.0, &data, &x);
  std::vector<double> polished = x;
  const double polished_value =
      Maximise(nlopt::LN_SBPLX, lo, hi, options.xtol_mm, options.local_max_evaluations,
               std::max(10.0 * options.xtol_mm, 0.01 * (hi - lo)), &data, &polished);
  if (polished_value >= value) x = polished;
  // Never report a robust choice worse than the nominal one.
  const double nominal_objective = PlacementObjectiveValue(
      config, curve, bootstrap, options.objective, result.nominal.lens_distance_mm);
  if (PlacementObjectiveValue(config, curve, bootstrap, options.objective, x[0]) <
      nominal_objective) {
    x[0] = result.nominal.lens_distance_mm;
  }
  result.robust = Describe(config, curve, bootstrap, x[0]);
  result.evaluations = data.evaluations;
  result.algorithm = fmt::format(
      "NLopt GN_DIRECT_L over [{}, {}] mm (max {} evaluations), then LN_SBPLX from its best point "
      "(max {}), xtol_abs {} mm; inner worst case exact (min of C_p at the ends of the spot range, "
      "C_p unimodal), spot range over 2001 focal lengths with the stem offset exact",
      lo, hi, options.global_max_evaluations, options.local_max_evaluations, options.xtol_mm);
  return result;
}

}  // namespace stemcut::tune
