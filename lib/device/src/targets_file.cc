#include "stemcut/device/targets_file.h"

#include <fmt/format.h>

#include <cmath>

#include "stemcut/core/csv.h"
#include "stemcut/core/error.h"
#include "stemcut/core/number.h"

namespace stemcut::device {

std::vector<controller::Target> ReadTargetsCsv(const std::string& path) {
  const CsvTable table = ReadCsvFile(path);
  const std::vector<std::string> expected = {"x_mm", "y_mm", "z_bottom_mm", "z_top_mm"};
  if (table.header != expected) {
    throw InputError({path, table.header_line, 0, ""},
                     std::string("expected the header ") + kTargetsHeader + " (gantry frame, mm)");
  }
  if (table.rows.size() > controller::config::kMaxTargets) {
    throw InputError(InFile(path), fmt::format("{} targets; the controller holds at most {}", table.rows.size(),
                                               controller::config::kMaxTargets));
  }
  std::vector<controller::Target> targets;
  for (const CsvRow& row : table.rows) {
    float v[4];
    for (int c = 0; c < 4; ++c) {
      const NumberParse n = ParseNumber(row.fields[static_cast<size_t>(c)]);
      if (n.status != NumberStatus::kOk || std::fabs(n.number.value) > 1e6) {
        throw InputError(table.Where(row, c), "expected a finite number of millimetres, got '" +
                                                  row.fields[static_cast<size_t>(c)] + "'");
      }
      v[c] = static_cast<float>(n.number.value);
    }
    if (v[3] < v[2]) throw InputError(table.Where(row, 3), "z_top_mm is below z_bottom_mm");
    targets.push_back({v[0], v[1], v[2], v[3]});
  }
  if (targets.empty()) throw InputError(InFile(path), "no targets (the table has a header and no rows)");
  return targets;
}

std::string FormatTargetsCsv(const std::vector<controller::Target>& targets) {
  std::string out = std::string(kTargetsHeader) + "\n";
  for (const controller::Target& t : targets) {
    out += fmt::format("{},{},{},{}\n", t.x_mm, t.y_mm, t.z_bottom_mm, t.z_top_mm);
  }
  return out;
}

void CheckTargetsInTravel(const std::vector<controller::Target>& targets, const params::ParamSet& params,
                          const std::string& path) {
  for (size_t i = 0; i < targets.size(); ++i) {
    if (!controller::TargetInTravel(targets[i], params)) {
      const controller::Target& t = targets[i];
      throw InputError(InFile(path),
                       fmt::format("target {} (x {}, y {}, z {}..{} mm) would leave the gantry's travel (x 0..{}, "
                                   "y {}..{}, z 0..{} mm with approach {} below, {} above)",
                                   i + 1, t.x_mm, t.y_mm, t.z_bottom_mm, t.z_top_mm,
                                   controller::config::kGantryTravelMm[0], controller::config::kRetractMm,
                                   controller::config::kGantryTravelMm[1], controller::config::kGantryTravelMm[2],
                                   params.approach_below_mm, params.approach_above_mm));
    }
  }
}

}  // namespace stemcut::device
