// Where run.json, the effective configuration beside a study's outputs,
// records each key of the manifest's table (study::kManifestKeys).
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <utility>

#include "stemcut/study/manifest.h"

namespace stemcut::testing {

// A JSON pointer into run.json for the manifest key (section, key): the
// same path, the first fit for "fits[]", except for the keys run.json
// names after what they hold. "*" stands for any element of a list.
inline std::string RunJsonPointer(const study::ManifestKey& k) {
  static const std::map<std::pair<std::string_view, std::string_view>, std::string> kRenamed = {
      {{"", "videos"}, "/timing_settings"},
      {{"videos", "timing"}, "/timing_settings"},
      {{"videos", "files"}, "/video_files"},
      {{"videos", "frame_rate"}, "/timing_settings/sequence_fps"},
      {{"videos", "regions"}, "/video_regions"},
      {{"videos", "corrections"}, "/corrections"},
      {{"", "checks"}, "/strict"},
      {{"checks", "strict"}, "/strict"},
      {{"checks", "exclude"}, "/exclude"},
      {{"checks.exclude[]", "trial"}, "/exclude/*/trial"},
      {{"checks.exclude[]", "video"}, "/exclude/*/video"},
      {{"checks.exclude[]", "reason"}, "/exclude/*/reason"},
  };
  if (const auto it = kRenamed.find({k.section, k.key}); it != kRenamed.end()) return it->second;
  const std::string section = k.section == "fits[]" ? "fits/0" : std::string(k.section);
  return (section.empty() ? "" : "/" + section) + "/" + std::string(k.key);
}

// Whether `record` holds `pointer` (as RunJsonPointer writes it).
inline bool RunJsonHolds(const nlohmann::json& record, const std::string& pointer) {
  const size_t any = pointer.find("/*/");
  if (any == std::string::npos) return record.contains(nlohmann::json::json_pointer(pointer));
  const nlohmann::json::json_pointer list(pointer.substr(0, any));
  if (!record.contains(list) || !record[list].is_array()) return false;
  for (const nlohmann::json& element : record[list]) {
    if (RunJsonHolds(element, pointer.substr(any + 2))) return true;
  }
  return false;
}

}  // namespace stemcut::testing
