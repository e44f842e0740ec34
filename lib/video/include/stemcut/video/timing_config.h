// Timing settings from a YAML file, so a whole session's videos share one setup:
//
//   timing:
//     roi: {spot: [x, y, w, h], exit: [x, y, w, h], fruit: [x, y, w, h]}  # any, pixels
//     capture_fps: 240        # slow-motion files; 0 = as stored
//     baseline_s: 0.2         # ... and every setting of STEMCUT_TIMING_SETTINGS (docs/timing.md)
//   videos: [trial01.mp4, trial02.mp4]   # relative to this file
//
// Every key is optional; an unknown key or a bad value is an InputError
// naming the file, line and key.
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "stemcut/video/timing.h"

namespace stemcut::video {

struct TimingConfig {
  TimingOptions timing;
  std::vector<std::string> videos;  // resolved against the file's directory
};

TimingConfig ReadTimingConfig(const std::string& path);

// Reads a region mapping {spot: [x, y, w, h], exit: ..., fruit: ...} (any of
// them) at `key`.
std::array<std::optional<Roi>, 3> ReadRoiSection(const std::string& path, const YAML::Node& node,
                                                 const std::string& key);

// Reads a `timing:` mapping (as in the file above) over *options.
void ReadTimingSection(const std::string& path, const YAML::Node& node, const std::string& prefix,
                       TimingOptions* options);

}  // namespace stemcut::video
