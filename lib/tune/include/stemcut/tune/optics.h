// Gaussian-beam focusing: spot diameter against lens-to-stem distance.
//
// A collimated beam of diameter D_in and beam quality M² at wavelength λ,
// focused by a lens of focal length f, has a waist (spot) diameter
//   D₀ = 4 M² λ f / (π D_in)
// and a Rayleigh range z_R = π D₀² / (4 M² λ). At a distance z from the focus
// the spot is D(z) = D₀ √(1 + (z / z_R)²), and a spot D ≥ D₀ is reached at
// z = ±z_R √((D / D₀)² − 1), i.e. at lens-to-stem distance L = f ± z. Far
// from focus D ≈ D_in |z| / f: every millimetre of focus shift changes the
// spot by D_in / f.
#pragma once

#include <optional>
#include <string>

namespace stemcut::tune {

struct LaserSpec {
  double wavelength_nm = 1064.0;  // > 0
  double m2 = 1.5;  // beam quality factor M², ≥ 1 (placeholder: confirm from the datasheet)
  double beam_diameter_mm = 7.0;  // collimated input beam diameter, > 0 (placeholder: confirm)
  bool values_confirmed = false;  // false while M² and D_in are placeholders
};

struct LensSpec {
  double focal_length_mm = 300.0;        // nominal, > 0
  double focal_length_tolerance = 0.01;  // relative, [0, 0.2): f lies in f (1 ± tolerance)
};

struct PlacementSpec {
  double lens_distance_min_mm = 250.0;  // mechanical range of L
  double lens_distance_max_mm = 350.0;
  double groove_width_mm = 4.0;  // the stem sits anywhere across it: L ± width / 2
};

struct OpticsConfig {
  LaserSpec laser;
  LensSpec lens;
  PlacementSpec placement;

  bool Validate(std::string* error) const;
};

class GaussianBeam {
 public:
  GaussianBeam(const LaserSpec& laser, double focal_length_mm);

  double waist_diameter_mm() const { return waist_mm_; }
  double rayleigh_range_mm() const { return rayleigh_mm_; }
  double focal_length_mm() const { return focal_mm_; }

  // Spot diameter at signed distance z from the focus.
  double DiameterAt(double z_mm) const;
  // |z| at which the spot is `spot_diameter_mm`; nullopt below the waist.
  std::optional<double> DefocusFor(double spot_diameter_mm) const;

 private:
  double waist_mm_;
  double rayleigh_mm_;
  double focal_mm_;
};

// Spot on a stem at lens distance L, with focal length f and the stem offset
// `offset_mm` from the groove centre (along the beam).
double SpotDiameter(const LaserSpec& laser, double focal_length_mm, double lens_distance_mm,
                    double offset_mm = 0.0);

// The range of spot diameters over the tolerance box: f in f (1 ± tol), stem
// offset in ±groove_width / 2. For each focal length the stem offset is
// handled exactly (D grows with |z|); focal lengths are sampled on a grid, and
// error_bound_mm bounds what the grid can miss (max |∂D/∂f| · step / 2).
struct SpotRange {
  double lo_mm = 0.0;
  double hi_mm = 0.0;
  double error_bound_mm = 0.0;
};
SpotRange SpotRangeOverTolerance(const OpticsConfig& config, double lens_distance_mm,
                                 int focal_samples = 2001);

}  // namespace stemcut::tune
