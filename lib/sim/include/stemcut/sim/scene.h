// A harvest scene for `stemcut sim`: the fruit to harvest, the machine's axis
// limits and plant constants, where each stem's cut time comes from, and the
// parameter sets to run it with. Read from YAML (data/sim/scene.yaml is the
// shipped 11-fruit scene and documents every key):
//
//   seed: 1                        # the cut-time draws
//   params: paper_demo_params.json # the baseline parameter set
//   tuned_params: ../../fits/paper/params.json   # for --compare
//   gantry:
//     max_speed_mm_s: [x, y, z]
//     max_accel_mm_s2: [x, y, z]
//     start_mm: [x, y, z]
//   plant: {fall_height_mm, fruit_length_mm, servo_speed_deg_s, lens_start_mm,
//           trapper_capture_mm, depth_capture_mm, cut_clearance_mm, stem_length_mm}
//   cut_time:
//     reference_s: 2.88                    # mean cut time measured at ...
//     reference_spot_diameter_mm: 0.9      # ... this spot and ...
//     reference_stem_diameter_mm: 2.24     # ... this stem diameter
//     log_sd: 0.2                          # fruit-to-fruit spread, in ln t
//     curve: ../../fits/paper/tuned.json   # C_p(D) for other spots (optional)
//   fruit:
//     - {x_mm, y_mm, z_bottom_mm, z_top_mm, stem_diameter_mm}
//
// A stem's cut time follows the cut-time model's scaling, t ∝ φ_s² / C_p(D),
// anchored at the reference:
//   t_i = reference_s · (φ_i / φ_ref)² · C_p(D_ref) / C_p(D) · exp(σ z_i − σ²/2)
// with z_i standard normal from the seed (the same draws for every parameter
// set, so scenarios compare fruit for fruit) and the −σ²/2 keeping the mean.
// Paths are relative to the scene file.
#pragma once

#include <string>
#include <vector>

#include "stemcut/models/model.h"
#include "stemcut/plant/plant.h"

namespace stemcut::sim {

struct CutTimeSource {
  double reference_s = 0.0;
  double reference_spot_diameter_mm = 0.0;
  double reference_stem_diameter_mm = 0.0;
  double log_sd = 0.0;
  // C_p(D): a `stemcut tune` result's curve (curve_path) or one written in
  // the scene (curve_path empty); no model: C_p taken as flat in D.
  std::string curve_path;
  const models::ModelInfo* model = nullptr;
  std::vector<double> curve_params;

  // The median cut time of a stem of this diameter at this spot, before the spread.
  double MedianS(double stem_diameter_mm, double spot_diameter_mm) const;
};

struct SceneFruit {
  controller::Target target;
  double stem_diameter_mm = 0.0;
};

struct Scene {
  std::string path;
  uint64_t seed = 1;
  std::string params_path;        // resolved against the scene's directory
  std::string tuned_params_path;  // empty when the scene names none
  plant::Config plant;            // approach_above_mm and trapper_closed_deg come from the params
  CutTimeSource cut_time;
  std::vector<SceneFruit> fruit;
};

// Reads and checks a scene; InputError naming the file, line and key.
Scene LoadScene(const std::string& path);

}  // namespace stemcut::sim
