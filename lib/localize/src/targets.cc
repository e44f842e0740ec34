#include "stemcut/localize/targets.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <stdexcept>

#include "stemcut/core/atomic_file.h"
#include "stemcut/core/csv.h"
#include "stemcut/core/error.h"
#include "stemcut/core/number.h"

namespace stemcut::localize {

std::string TargetsCsv(const std::vector<controller::Target>& targets) {
  if (targets.size() > controller::config::kMaxTargets) {
    throw std::invalid_argument(fmt::format("{} targets: the controller takes at most {}",
                                            targets.size(), controller::config::kMaxTargets));
  }
  std::string out(kTargetsCsvHeader);
  out += "\n";
  for (const controller::Target& t : targets) {
    for (float v : {t.x_mm, t.y_mm, t.z_bottom_mm, t.z_top_mm}) {
      if (!std::isfinite(v)) throw std::invalid_argument("a target value is not finite");
    }
    // {fmt} prints a float as the shortest decimal that reads back as that float.
    out += fmt::format("{},{},{},{}\n", t.x_mm, t.y_mm, t.z_bottom_mm, t.z_top_mm);
  }
  return out;
}

void WriteTargetsCsv(const std::string& path, const std::vector<controller::Target>& targets) {
  WriteFileAtomic(path, TargetsCsv(targets));
}

std::vector<controller::Target> ReadTargetsCsv(const std::string& path,
                                               const params::ParamSet* params) {
  const std::string bytes = ReadFile(path);
  // The header alone is an empty list (the CSV reader wants rows).
  std::string_view bare = bytes;
  if (bare.substr(0, 3) == "\xEF\xBB\xBF") bare.remove_prefix(3);
  while (!bare.empty() && (bare.back() == '\n' || bare.back() == '\r')) bare.remove_suffix(1);
  if (bare == kTargetsCsvHeader) return {};
  const CsvTable table = ParseCsv(bytes, path);
  std::string header;
  for (size_t i = 0; i < table.header.size(); ++i) header += (i ? "," : "") + table.header[i];
  if (header != kTargetsCsvHeader) {
    throw InputError(
        SourceLocation{path, table.header_line, 0, ""},
        "expected the header '" + std::string(kTargetsCsvHeader) + "', got '" + header + "'");
  }
  if (table.rows.size() > controller::config::kMaxTargets) {
    throw InputError(SourceLocation{path, table.rows[controller::config::kMaxTargets].line, 0, ""},
                     fmt::format("{} targets: the controller takes at most {}", table.rows.size(),
                                 controller::config::kMaxTargets));
  }
  std::vector<controller::Target> targets;
  for (const CsvRow& row : table.rows) {
    float v[4];
    for (int c = 0; c < 4; ++c) {
      const std::string_view text = TrimBlanks(row.fields[c]);
      const char* end = text.data() + text.size();
      const auto [ptr, ec] = std::from_chars(text.data(), end, v[c]);
      if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(v[c])) {
        throw InputError(table.Where(row, c),
                         "expected a finite number of mm, got '" + row.fields[c] + "'");
      }
    }
    controller::Target t;
    t.x_mm = v[0], t.y_mm = v[1], t.z_bottom_mm = v[2], t.z_top_mm = v[3];
    if (t.z_top_mm < t.z_bottom_mm) {
      throw InputError(table.Where(row, 3), "expected z_top_mm at or above z_bottom_mm");
    }
    if (params != nullptr && !controller::TargetInTravel(t, *params)) {
      throw InputError(
          SourceLocation{path, row.line, 0, ""},
          fmt::format("target ({}, {}, {}..{}) mm leaves the gantry's travel (x 0–{}, y {}–{}, z "
                      "0–{} mm with the approach {} mm below and {} mm above)",
                      t.x_mm, t.y_mm, t.z_bottom_mm, t.z_top_mm,
                      controller::config::kGantryTravelMm[0], controller::config::kRetractMm,
                      controller::config::kGantryTravelMm[1],
                      controller::config::kGantryTravelMm[2], params->approach_below_mm,
                      params->approach_above_mm));
    }
    targets.push_back(t);
  }
  return targets;
}

}  // namespace stemcut::localize
