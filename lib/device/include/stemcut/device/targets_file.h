// The harvest targets file: what `stemcut targets` and `stemcut harvest`
// send to the controller, and what `stemcut localize` writes.
//
// A CSV table with exactly the header
//   x_mm,y_mm,z_bottom_mm,z_top_mm
// one row per target in harvest order, in the gantry frame (mm from its home
// corner; controller/config.h gives the travel), each the fruit's bounding
// box: x, y of the groove centre under it, its lower bound and its top. At
// most controller::config::kMaxTargets rows; z_top_mm ≥ z_bottom_mm; every
// value finite. Whether a target's cycle stays inside the travel depends on
// the parameter set's approach offsets, so that is checked against a set
// (CheckTargetsInTravel), not here.
#pragma once

#include <string>
#include <vector>

#include "stemcut/controller/controller.h"

namespace stemcut::device {

inline constexpr const char* kTargetsHeader = "x_mm,y_mm,z_bottom_mm,z_top_mm";

// Reads a targets file; InputError naming the file, line and column for
// anything else than the format above.
std::vector<controller::Target> ReadTargetsCsv(const std::string& path);
// The file's text (shortest round-trip numbers).
std::string FormatTargetsCsv(const std::vector<controller::Target>& targets);

// InputError naming `path` and the first target (1-based row) whose cycle
// would leave the gantry's travel with `params`' approach offsets.
void CheckTargetsInTravel(const std::vector<controller::Target>& targets, const params::ParamSet& params,
                          const std::string& path);

}  // namespace stemcut::device
