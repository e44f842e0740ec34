#include "stemcut/video/timing_config.h"

#include <filesystem>
#include <map>

#include "stemcut/core/yaml_input.h"

namespace stemcut::video {

std::array<std::optional<Roi>, 3> ReadRoiSection(const std::string& path, const YAML::Node& roi,
                                                 const std::string& roi_key) {
  if (!roi.IsMap())
    throw InputError(YamlWhere(path, roi, roi_key), "expected a mapping of spot, exit, fruit");
  CheckYamlKeys(path, roi, roi_key + ".", {"spot", "exit", "fruit"});
  std::array<std::optional<Roi>, 3> out;
  for (RoiKind k : kRoiKinds) {
    const std::string name = ToString(k);
    const YAML::Node r = roi[name];
    if (!r) continue;
    // Read wide and bounded, so that x + w cannot overflow anywhere later.
    const auto v = YamlAs<std::vector<long long>>(path, r, roi_key + "." + name, "[x, y, w, h]");
    if (v.size() != 4 || v[0] < 0 || v[1] < 0 || v[2] <= 0 || v[3] <= 0 ||
        v[0] + v[2] > kMaxRoiExtentPx || v[1] + v[3] > kMaxRoiExtentPx) {
      throw InputError(YamlWhere(path, r, roi_key + "." + name),
                       "expected [x, y, w, h] with x, y ≥ 0, w, h > 0 and x + w, y + h ≤ " +
                           std::to_string(kMaxRoiExtentPx) + " px for '" + roi_key + "." + name +
                           "'");
    }
    out[static_cast<int>(k)] = Roi{static_cast<int>(v[0]), static_cast<int>(v[1]),
                                   static_cast<int>(v[2]), static_cast<int>(v[3])};
  }
  return out;
}

void ReadTimingSection(const std::string& path, const YAML::Node& node, const std::string& prefix,
                       TimingOptions* options) {
  if (!node.IsMap())
    throw InputError(YamlWhere(path, node, prefix), "expected a mapping for '" + prefix + "'");
  std::map<std::string, double*> numbers = {{"capture_fps", &options->capture_fps}};
  for (const TimingSettingInfo& s : kTimingSettings)
    numbers[std::string(s.key)] = &(options->*s.field);
  std::set<std::string> known = {"roi"};
  for (const auto& [k, v] : numbers) known.insert(k);
  CheckYamlKeys(path, node, prefix + ".", known);
  for (const auto& [key, target] : numbers) {
    if (node[key]) *target = YamlAs<double>(path, node[key], prefix + "." + key, "a number");
  }
  if (const YAML::Node roi = node["roi"])
    options->SetRegions(ReadRoiSection(path, roi, prefix + ".roi"));
  std::string error;
  if (!options->Validate(&error)) throw InputError(YamlWhere(path, node, prefix), error);
}

TimingConfig ReadTimingConfig(const std::string& path) {
  return WithYamlErrors(path, [&] {
    const YAML::Node root = LoadYamlMap(path);
    CheckYamlKeys(path, root, "", {"timing", "videos"});
    TimingConfig config;
    if (root["timing"]) ReadTimingSection(path, root["timing"], "timing", &config.timing);
    if (const YAML::Node videos = root["videos"]) {
      const auto list =
          YamlAs<std::vector<std::string>>(path, videos, "videos", "a list of video paths");
      const std::filesystem::path dir = std::filesystem::path(path).parent_path();
      for (const auto& v : list) {
        const std::filesystem::path p(v);
        config.videos.push_back(p.is_absolute() || dir.empty() ? p.string() : (dir / p).string());
      }
    }
    return config;
  });
}

}  // namespace stemcut::video
