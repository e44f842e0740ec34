// Synthetic per-trial studies with a known ground truth, for tests and demos.
//
// For every setting (spot diameter × lateral speed) it draws
// trials_per_setting trials. Each trial's stem diameter is
// N(stem_diameter_mean_mm, stem_diameter_sd_mm) clipped to
// [stem_diameter_min_mm, stem_diameter_max_mm]. The true pierce time follows
// from the definition of C_p: t_p = φ_s · φ_ls / C_p(φ_ls); the true cut time
// from the cut-time model t_c = cut_k · (π φ_s² / 4) / C_p(φ_ls). Measured
// times carry multiplicative log-normal noise exp(timing_noise · z). With
// outlier on, one trial (chosen by the seed) has its time multiplied by
// outlier_factor and says so in its notes. Same options, same seed: same
// table, byte for byte, on any machine.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "stemcut/models/model.h"
#include "stemcut/trials/trial.h"

namespace stemcut::synth {

// A ground-truth curve: a model from the library and its parameter values.
struct TrueCurve {
  const models::ModelInfo* model = nullptr;
  std::vector<double> params;

  double operator()(double spot_diameter_mm) const;
  // "lognormal(c_star_mm2_s=1.6, d_star_mm=0.85, s=0.7)"
  std::string ToString() const;
};

// Parses "NAME:param=value,param=value" (all of the model's parameters, each
// positive). Throws InputError naming the problem.
TrueCurve ParseTrueCurve(const std::string& text);

struct StudyOptions {
  // Experiment of every trial; spot sweeps record pierce times, lateral_speed
  // and harvest record cut times.
  Experiment experiment = Experiment::kSpotFine;
  std::string session = "synth";
  // Spot diameters in mm, each > 0.
  std::vector<double> spot_diameters_mm = {0.5, 0.6, 0.8, 0.9, 1.0, 1.1};
  // Lateral laser speeds in mm/s, each > 0; empty = not recorded (not allowed
  // for lateral_speed).
  std::vector<double> lateral_speeds_mm_s;
  int trials_per_setting = 10;          // ≥ 1
  double stem_diameter_mean_mm = 2.25;  // > 0
  double stem_diameter_sd_mm = 0.1;     // ≥ 0
  double stem_diameter_min_mm = 2.1;    // clip range, 0 < min ≤ mean ≤ max
  double stem_diameter_max_mm = 2.4;
  double timing_noise = 0.10;   // σ of ln(time), ≥ 0
  double cut_k = 1.0;           // cut-time model factor, > 0
  bool outlier = false;         // add one outlying trial
  double outlier_factor = 3.0;  // its time multiplier, > 0
  uint64_t seed = 1;
  std::string trial_id_prefix = "T";  // trial ids are PREFIX0001, PREFIX0002, ...

  bool Validate(std::string* error) const;
};

// The generated trials, in setting order. Requires options.Validate().
std::vector<Trial> GenerateStudy(const TrueCurve& truth, const StudyOptions& options);

// The trials as a per-trial CSV in the data vocabulary, with comment lines
// recording the generator's settings first.
std::string StudyToCsv(const std::vector<Trial>& trials, const TrueCurve& truth,
                       const StudyOptions& options);

}  // namespace stemcut::synth
