// The target list the controller takes over the link (`stemcut targets send`):
// a CSV file with exactly the header
//
//   x_mm,y_mm,z_bottom_mm,z_top_mm
//
// and one row per target in harvest order: the gantry frame, mm from its
// home corner (controller::Target), each value the shortest decimal that
// reads back as the same float. At most controller::config::kMaxTargets rows.
// data/README.md documents the format.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "stemcut/controller/controller.h"
#include "stemcut/params/schema.h"

namespace stemcut::localize {

inline constexpr std::string_view kTargetsCsvHeader = "x_mm,y_mm,z_bottom_mm,z_top_mm";

// The CSV text. Throws std::invalid_argument beyond the controller's capacity
// or for a non-finite value (the localization never makes either).
std::string TargetsCsv(const std::vector<controller::Target>& targets);
// Writes it atomically.
void WriteTargetsCsv(const std::string& path, const std::vector<controller::Target>& targets);

// Reads a targets file. InputError naming the file, line and column for: a
// header that is not exactly kTargetsCsvHeader, a value that is not a
// finite number, z_top_mm below z_bottom_mm, more than kMaxTargets rows,
// and, when `params` is given, a target outside the gantry's travel for it
// (controller::TargetInTravel). An empty list (header only) is valid.
std::vector<controller::Target> ReadTargetsCsv(const std::string& path,
                                               const params::ParamSet* params = nullptr);

}  // namespace stemcut::localize
