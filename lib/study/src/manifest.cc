#include "stemcut/study/manifest.h"

#include <fmt/format.h>

#include <filesystem>
#include <regex>
#include <set>

#include "stemcut/core/vocabulary.h"
#include "stemcut/core/yaml_input.h"
#include "stemcut/video/timing.h"
#include "stemcut/video/timing_config.h"

namespace stemcut::study {
namespace {

namespace fs = std::filesystem;

// The keys of one section of kManifestKeys.
std::set<std::string> KeysOf(std::string_view section) {
  std::set<std::string> keys;
  for (const ManifestKey& k : kManifestKeys) {
    if (k.section == section) keys.emplace(k.key);
  }
  return keys;
}

bool ValidName(const std::string& s) {
  static const std::regex pattern("[a-z0-9_-]+");
  return std::regex_match(s, pattern);
}

class Reader {
 public:
  explicit Reader(Manifest* m) : m_(*m) {}

  std::string Resolve(const YAML::Node& node, const std::string& key, bool must_exist = true) {
    const auto value = YamlAs<std::string>(m_.path, node, key, "a path");
    const fs::path p = fs::path(value).lexically_normal();
    const fs::path on_disk = p.is_absolute() || m_.dir.empty() ? p : fs::path(m_.dir) / p;
    std::error_code ec;
    if (must_exist && !fs::exists(on_disk, ec)) {
      std::string file;
      int k = 0;
      if (video::ParseTrialName(on_disk.string(), &file, &k) && fs::exists(file, ec)) {
        throw InputError(YamlWhere(m_.path, node, key),
                         fmt::format("'{}': '{}' is a trial of a recording; name its recording, {}",
                                     key, value, value.substr(0, value.rfind('#'))));
      }
      throw InputError(YamlWhere(m_.path, node, key), "'" + key + "': no such file: " + value);
    }
    return p.generic_string();  // relative to the manifest: the run works from its directory
  }

  std::vector<std::string> Paths(const YAML::Node& node, const std::string& key) {
    if (!node.IsSequence() || node.size() == 0) {
      throw InputError(YamlWhere(m_.path, node, key),
                       "expected a non-empty list of paths for '" + key + "'");
    }
    std::vector<std::string> out;
    for (size_t i = 0; i < node.size(); ++i) out.push_back(Resolve(node[i], key));
    return out;
  }

  template <typename T>
  T Get(const YAML::Node& map, const std::string& prefix, const char* key, T fallback,
        const char* expected) {
    const YAML::Node n = map[key];
    return n ? YamlAs<T>(m_.path, n, prefix + key, expected) : fallback;
  }

  YAML::Node Required(const YAML::Node& map, const std::string& key) {
    const YAML::Node n = map[key];
    if (!n) throw InputError(YamlWhere(m_.path, map, key), "missing key '" + key + "'");
    return n;
  }

  void Read() {
    const YAML::Node root = LoadYamlMap(m_.path);
    CheckYamlKeys(m_.path, root, "", KeysOf(""));
    m_.study = YamlAs<std::string>(m_.path, Required(root, "study"), "study", "a name");
    if (!ValidName(m_.study)) {
      throw InputError(YamlWhere(m_.path, root["study"], "study"),
                       "study name must match [a-z0-9_-]+");
    }
    m_.title = Get<std::string>(root, "", "title", m_.study, "text");
    m_.tables = Paths(Required(root, "tables"), "tables");
    if (const YAML::Node v = root["videos"]) {
      CheckYamlKeys(m_.path, v, "videos.", KeysOf("videos"));
      if (const YAML::Node regions = v["regions"]) {
        if (!regions.IsMap()) {
          throw InputError(YamlWhere(m_.path, regions, "videos.regions"),
                           "expected a mapping of video paths to regions for 'videos.regions'");
        }
        for (const auto& entry : regions) {
          const std::string video = Resolve(entry.first, "videos.regions");
          m_.video_regions[video] =
              video::ReadRoiSection(m_.path, entry.second, "videos.regions." + video);
        }
      }
      if (v["corrections"]) m_.corrections = Resolve(v["corrections"], "videos.corrections");
      if (v["frame_rate"]) {
        m_.sequence_fps = YamlAs<double>(m_.path, v["frame_rate"], "videos.frame_rate", "a number");
        if (!(m_.sequence_fps > 0.0 && m_.sequence_fps <= 1e7)) {
          throw InputError(
              YamlWhere(m_.path, v["frame_rate"], "videos.frame_rate"),
              "expected a capture rate in (0, 10000000] frames/s for 'videos.frame_rate'");
        }
      }
      if (v["timing"]) video::ReadTimingSection(m_.path, v["timing"], "videos.timing", &m_.timing);
      if (v["files"]) m_.video_files = Paths(v["files"], "videos.files");
    }
    if (const YAML::Node l = root["lateral"]) {
      CheckYamlKeys(m_.path, l, "lateral.", KeysOf("lateral"));
      m_.lateral_tables = Paths(Required(l, "tables"), "lateral.tables");
      m_.lateral_alpha = Get<double>(l, "lateral.", "alpha", 0.05, "a number");
      if (!(m_.lateral_alpha > 0 && m_.lateral_alpha < 0.5)) {
        throw InputError(YamlWhere(m_.path, l["alpha"], "lateral.alpha"),
                         "lateral.alpha must be in (0, 0.5)");
      }
    }
    const YAML::Node fits = Required(root, "fits");
    if (!fits.IsSequence() || fits.size() == 0) {
      throw InputError(YamlWhere(m_.path, fits, "fits"), "expected a non-empty list of fits");
    }
    for (size_t i = 0; i < fits.size(); ++i) {
      const YAML::Node f = fits[i];
      const std::string prefix = "fits[" + std::to_string(i) + "].";
      CheckYamlKeys(m_.path, f, prefix, KeysOf("fits[]"));
      FitSpec spec;
      spec.name = YamlAs<std::string>(m_.path, Required(f, "name"), prefix + "name", "a name");
      if (!ValidName(spec.name)) {
        throw InputError(YamlWhere(m_.path, f["name"], prefix + "name"),
                         "fit name must match [a-z0-9_-]+");
      }
      for (const auto& other : m_.fits) {
        if (other.name == spec.name) {
          throw InputError(YamlWhere(m_.path, f["name"], prefix + "name"),
                           "two fits are named '" + spec.name + "'");
        }
      }
      spec.tables = Paths(Required(f, "tables"), prefix + "tables");
      if (f["sessions"]) {
        spec.data.sessions = YamlAs<std::vector<std::string>>(
            m_.path, f["sessions"], prefix + "sessions", "a list of session names");
      }
      if (f["experiments"]) {
        spec.data.experiments.clear();
        for (const auto& name : YamlAs<std::vector<std::string>>(
                 m_.path, f["experiments"], prefix + "experiments", "a list of experiments")) {
          Experiment e;
          if (!FromString(name, &e) || !MeasuresPierce(e)) {
            throw InputError(
                YamlWhere(m_.path, f["experiments"], prefix + "experiments"),
                "'" + name + "' is not a pierce experiment (spot_coarse or spot_fine)");
          }
          spec.data.experiments.push_back(e);
        }
      }
      spec.options.model = Get<std::string>(f, prefix, "model", "auto", "a model name");
      spec.options.joint = Get<bool>(f, prefix, "joint", false, "true or false");
      const std::string noise =
          Get<std::string>(f, prefix, "noise", "additive", "additive or multiplicative");
      if (!optimum::FromString(noise, &spec.options.noise)) {
        throw InputError(YamlWhere(m_.path, f["noise"], prefix + "noise"),
                         "noise must be additive or multiplicative");
      }
      spec.options.sandwich = Get<bool>(f, prefix, "sandwich", false, "true or false");
      const std::string loss = Get<std::string>(f, prefix, "loss", "none", "none, huber or cauchy");
      if (!fit::FromString(loss, &spec.options.loss)) {
        throw InputError(YamlWhere(m_.path, f["loss"], prefix + "loss"),
                         "loss must be none, huber or cauchy");
      }
      spec.options.bootstrap = Get<int>(f, prefix, "bootstrap", 0, "a count");
      spec.options.seed = Get<uint64_t>(f, prefix, "seed", 1, "a seed (integer ≥ 0)");
      spec.options.profile = Get<bool>(f, prefix, "profile", true, "true or false");
      std::string error;
      if (!spec.options.Validate(&error)) throw InputError(YamlWhere(m_.path, f, prefix), error);
      m_.fits.push_back(std::move(spec));
    }
    if (const YAML::Node t = root["tune"]) {
      CheckYamlKeys(m_.path, t, "tune.", KeysOf("tune"));
      TuneSpec spec;
      spec.fit = YamlAs<std::string>(m_.path, Required(t, "fit"), "tune.fit", "a fit name");
      bool known = false;
      for (const auto& f : m_.fits) known = known || f.name == spec.fit;
      if (!known)
        throw InputError(YamlWhere(m_.path, t["fit"], "tune.fit"),
                         "no fit named '" + spec.fit + "'");
      spec.optics = Resolve(Required(t, "optics"), "tune.optics");
      spec.harvester = Resolve(Required(t, "harvester"), "tune.harvester");
      spec.cut_tables = Paths(Required(t, "cut_tables"), "tune.cut_tables");
      const std::string objective =
          Get<std::string>(t, "tune.", "objective", "worst_case", "an objective");
      if (!tune::FromString(objective, &spec.objective)) {
        throw InputError(YamlWhere(m_.path, t["objective"], "tune.objective"),
                         "tune.objective must be worst_case or expected_worst_case");
      }
      m_.tune = spec;
    }
    if (const YAML::Node l = root["localize"]) {
      CheckYamlKeys(m_.path, l, "localize.", KeysOf("localize"));
      LocalizeSpec spec;
      spec.cameras = Paths(Required(l, "cameras"), "localize.cameras");
      spec.rig = Resolve(Required(l, "rig"), "localize.rig");
      if (l["config"]) spec.config = Resolve(l["config"], "localize.config");
      if (l["params"]) spec.params = Resolve(l["params"], "localize.params");
      if (l["scene_template"])
        spec.scene_template = Resolve(l["scene_template"], "localize.scene_template");
      m_.localize = spec;
    }
    if (const YAML::Node c = root["checks"]) {
      CheckYamlKeys(m_.path, c, "checks.", KeysOf("checks"));
      m_.strict = Get<bool>(c, "checks.", "strict", false, "true or false");
      if (const YAML::Node list = c["exclude"]) {
        if (!list.IsSequence()) {
          throw InputError(
              YamlWhere(m_.path, list, "checks.exclude"),
              "expected a list of {trial: ID, reason: TEXT} or {video: PATH, reason: TEXT}");
        }
        for (size_t i = 0; i < list.size(); ++i) {
          const YAML::Node e = list[i];
          const std::string prefix = "checks.exclude[" + std::to_string(i) + "].";
          CheckYamlKeys(m_.path, e, prefix, KeysOf("checks.exclude[]"));
          Exclusion x;
          x.where = YamlWhere(m_.path, e, prefix);
          if (e["trial"])
            x.trial = YamlAs<std::string>(m_.path, e["trial"], prefix + "trial", "a trial_id");
          if (e["video"]) x.video = Resolve(e["video"], prefix + "video", false);
          if (x.trial.empty() == x.video.empty()) {
            throw InputError(YamlWhere(m_.path, e, prefix),
                             "'" + prefix.substr(0, prefix.size() - 1) +
                                 "' needs exactly one of 'trial' and 'video'");
          }
          x.reason = YamlAs<std::string>(m_.path, Required(e, "reason"), prefix + "reason", "text");
          if (x.reason.find_first_not_of(" \t") == std::string::npos) {
            throw InputError(YamlWhere(m_.path, e["reason"], prefix + "reason"),
                             "an exclusion needs a written reason");
          }
          m_.exclusions.push_back(std::move(x));
        }
      }
    }
    const YAML::Node out = Required(root, "outputs");
    CheckYamlKeys(m_.path, out, "outputs.", KeysOf("outputs"));
    m_.fits_dir = Resolve(Required(out, "fits"), "outputs.fits", false);
    m_.reports_dir = Resolve(Required(out, "reports"), "outputs.reports", false);
  }

 private:
  Manifest& m_;
};

}  // namespace

Manifest ReadManifest(const std::string& path) {
  Manifest m;
  m.path = path;
  m.dir = fs::path(path).parent_path().string();
  WithYamlErrors(path, [&] {
    Reader(&m).Read();
    return 0;
  });
  return m;
}

}  // namespace stemcut::study
