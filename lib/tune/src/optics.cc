#include "stemcut/tune/optics.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace stemcut::tune {

bool OpticsConfig::Validate(std::string* error) const {
  auto fail = [&](std::string m) {
    *error = std::move(m);
    return false;
  };
  if (!(laser.wavelength_nm > 0.0)) return fail("laser.wavelength_nm must be > 0");
  if (!(laser.m2 >= 1.0)) return fail("laser.m2 must be >= 1");
  if (!(laser.beam_diameter_mm > 0.0)) return fail("laser.beam_diameter_mm must be > 0");
  if (!(lens.focal_length_mm > 0.0)) return fail("lens.focal_length_mm must be > 0");
  if (!(lens.focal_length_tolerance >= 0.0 && lens.focal_length_tolerance < 0.2)) {
    return fail("lens.focal_length_tolerance must be in [0, 0.2)");
  }
  if (!(placement.lens_distance_min_mm > 0.0 &&
        placement.lens_distance_min_mm < placement.lens_distance_max_mm)) {
    return fail("placement: need 0 < lens_distance_min_mm < lens_distance_max_mm");
  }
  if (!(placement.groove_width_mm >= 0.0)) return fail("placement.groove_width_mm must be >= 0");
  return true;
}

GaussianBeam::GaussianBeam(const LaserSpec& laser, double focal_length_mm)
    : focal_mm_(focal_length_mm) {
  const double lambda_mm = laser.wavelength_nm * 1e-6;
  waist_mm_ =
      4.0 * laser.m2 * lambda_mm * focal_length_mm / (std::numbers::pi * laser.beam_diameter_mm);
  rayleigh_mm_ = std::numbers::pi * waist_mm_ * waist_mm_ / (4.0 * laser.m2 * lambda_mm);
}

double GaussianBeam::DiameterAt(double z_mm) const {
  const double u = z_mm / rayleigh_mm_;
  return waist_mm_ * std::sqrt(1.0 + u * u);
}

std::optional<double> GaussianBeam::DefocusFor(double spot_diameter_mm) const {
  if (spot_diameter_mm < waist_mm_) return std::nullopt;
  const double r = spot_diameter_mm / waist_mm_;
  return rayleigh_mm_ * std::sqrt(r * r - 1.0);
}

double SpotDiameter(const LaserSpec& laser, double focal_length_mm, double lens_distance_mm,
                    double offset_mm) {
  return GaussianBeam(laser, focal_length_mm)
      .DiameterAt(lens_distance_mm + offset_mm - focal_length_mm);
}

SpotRange SpotRangeOverTolerance(const OpticsConfig& config, double lens_distance_mm,
                                 int focal_samples) {
  const double f = config.lens.focal_length_mm;
  const double f_lo = f * (1.0 - config.lens.focal_length_tolerance);
  const double f_hi = f * (1.0 + config.lens.focal_length_tolerance);
  const double half = config.placement.groove_width_mm / 2.0;
  SpotRange range{std::numeric_limits<double>::max(), 0.0, 0.0};
  const int n = std::max(focal_samples, 2);
  double z_extreme = 0.0;
  for (int i = 0; i < n; ++i) {
    const double fi = f_lo + (f_hi - f_lo) * i / (n - 1);
    const GaussianBeam beam(config.laser, fi);
    // For this focal length the stem offset moves z over [z1, z2]; D grows
    // with |z|, so its extremes over the offset are exact.
    const double z1 = lens_distance_mm - half - fi;
    const double z2 = lens_distance_mm + half - fi;
    const double z_min = (z1 <= 0.0 && z2 >= 0.0) ? 0.0 : std::min(std::abs(z1), std::abs(z2));
    const double z_max = std::max(std::abs(z1), std::abs(z2));
    z_extreme = std::max(z_extreme, z_max);
    range.lo_mm = std::min(range.lo_mm, beam.DiameterAt(z_min));
    range.hi_mm = std::max(range.hi_mm, beam.DiameterAt(z_max));
  }
  // Bound on what sampling f can miss. With D² = (k f)² + (z D_in / f)²,
  // k = 4 M² λ / (π D_in) and z = L + offset − f:
  //   |∂D/∂f| ≤ k + (D_in / f) (1 + |z| / f),
  // so an extreme between two samples h apart is at most that times h / 2
  // beyond the nearer sample.
  const double k = GaussianBeam(config.laser, 1.0).waist_diameter_mm();
  const double slope = k + config.laser.beam_diameter_mm / f_lo * (1.0 + z_extreme / f_lo);
  range.error_bound_mm = slope * (f_hi - f_lo) / (n - 1) / 2.0;
  return range;
}

}  // namespace stemcut::tune
