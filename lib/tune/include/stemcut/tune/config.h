// The optics and harvester configuration files (YAML), read strictly: an
// unknown key, a missing one or a value out of range is an InputError naming
// the file, the line and the key.
#pragma once

#include <string>

#include "stemcut/tune/optics.h"

namespace stemcut::tune {

struct HarvesterConfig {
  double lateral_speed_mm_s = 96.0;        // lens sweep speed (the paper's 0.5 mm pilot)
  double lateral_stroke_mm = 4.0;          // lens sweep stroke
  double max_stem_diameter_mm = 3.0;       // the largest stem the on-time limit must cut
  double typical_stem_diameter_mm = 2.25;  // for the expected cut time
  double on_time_safety_margin = 1.5;      // on-time limit = upper prediction bound × this, ≥ 1
  double approach_below_mm = 30.0;         // below the fruit's lower bound
  double approach_above_mm = 20.0;         // above the fruit's top
  double trapper_open_deg = 90.0;
  double trapper_closed_deg = 120.0;
  double beam_debounce_ms = 5.0;

  bool Validate(std::string* error) const;
};

OpticsConfig ReadOpticsConfig(const std::string& path);
HarvesterConfig ReadHarvesterConfig(const std::string& path);

}  // namespace stemcut::tune
