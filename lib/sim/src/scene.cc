#include "stemcut/sim/scene.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "stemcut/controller/config.h"
#include "stemcut/core/atomic_file.h"
#include "stemcut/core/error.h"
#include "stemcut/core/json_input.h"
#include "stemcut/core/yaml_input.h"
#include "stemcut/models/all_models.h"

namespace stemcut::sim {

namespace fs = std::filesystem;

double CutTimeSource::MedianS(double stem_diameter_mm, double spot_diameter_mm) const {
  const double stem_ratio = stem_diameter_mm / reference_stem_diameter_mm;
  double cp_ratio = 1.0;  // C_p(D_ref) / C_p(D)
  if (model != nullptr) {
    cp_ratio = model->evaluate(curve_params.data(), reference_spot_diameter_mm) /
               model->evaluate(curve_params.data(), spot_diameter_mm);
  }
  return reference_s * stem_ratio * stem_ratio * cp_ratio;
}

namespace {

double Positive(const std::string& path, const YAML::Node& node, const std::string& key) {
  const double v = YamlAs<double>(path, node, key, "a number");
  if (!(v > 0.0) || !std::isfinite(v)) {
    throw InputError(YamlWhere(path, node, key), "expected a positive number for '" + key + "'");
  }
  return v;
}

double Number(const std::string& path, const YAML::Node& node, const std::string& key) {
  const double v = YamlAs<double>(path, node, key, "a number");
  if (!std::isfinite(v))
    throw InputError(YamlWhere(path, node, key), "expected a finite number for '" + key + "'");
  return v;
}

// A [x, y, z] list of numbers into out[3].
void Triple(const std::string& path, const YAML::Node& node, const std::string& key, bool positive,
            float* out) {
  if (!node.IsSequence() || node.size() != 3) {
    throw InputError(YamlWhere(path, node, key),
                     "expected a list of 3 numbers [x, y, z] for '" + key + "'");
  }
  for (size_t i = 0; i < 3; ++i) {
    const std::string k = key + "[" + std::to_string(i) + "]";
    out[i] = static_cast<float>(positive ? Positive(path, node[i], k) : Number(path, node[i], k));
  }
}

std::string Resolve(const fs::path& dir, const std::string& relative) {
  return (dir / relative).lexically_normal().string();
}

// The model named in a curve, from the models' table.
const models::ModelInfo* CurveModel(const std::string& name, const SourceLocation& where) {
  const models::ModelInfo* model = models::FindModel(name);
  if (model == nullptr) {
    throw InputError(where, "unknown C_p model '" + name + "' (expected one of " +
                                models::ModelNamesList() + ")");
  }
  return model;
}

void CheckParamCount(const CutTimeSource& source, const SourceLocation& where) {
  if (static_cast<int>(source.curve_params.size()) != source.model->num_params()) {
    throw InputError(where, "curve.params has " + std::to_string(source.curve_params.size()) +
                                " values, model '" + std::string(source.model->name) + "' takes " +
                                std::to_string(source.model->num_params()));
  }
}

// cut_time.curve as a file: a `stemcut tune` result's curve.model and
// curve.params.
void LoadCurveFile(const std::string& scene_path, const YAML::Node& node, CutTimeSource* source) {
  std::error_code ec;
  if (!fs::is_regular_file(source->curve_path, ec)) {
    throw InputError(YamlWhere(scene_path, node, "cut_time.curve"),
                     "cannot read '" + source->curve_path + "'");
  }
  const nlohmann::json j = ReadJsonFile(source->curve_path, kMaxTableBytes);
  try {
    source->model =
        CurveModel(j.at("curve").at("model").get<std::string>(), InFile(source->curve_path));
    source->curve_params = j.at("curve").at("params").get<std::vector<double>>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(
        InFile(source->curve_path),
        std::string("expected a tune result with curve.model and curve.params (") + e.what() + ")");
  }
  CheckParamCount(*source, InFile(source->curve_path));
}

// cut_time.curve written in the scene: {model: NAME, params: [...]}.
void ReadInlineCurve(const std::string& path, const YAML::Node& curve, CutTimeSource* source) {
  CheckYamlKeys(path, curve, "cut_time.curve.", {"model", "params"});
  for (const char* key : {"model", "params"}) {
    if (!curve[key])
      throw InputError(YamlWhere(path, curve, "cut_time.curve"),
                       std::string("missing 'cut_time.curve.") + key + "'");
  }
  source->model =
      CurveModel(YamlAs<std::string>(path, curve["model"], "cut_time.curve.model", "a model name"),
                 YamlWhere(path, curve["model"], "cut_time.curve.model"));
  const YAML::Node params = curve["params"];
  if (!params.IsSequence()) {
    throw InputError(YamlWhere(path, params, "cut_time.curve.params"),
                     "expected a list of numbers for 'cut_time.curve.params'");
  }
  source->curve_params.clear();
  for (size_t i = 0; i < params.size(); ++i)
    source->curve_params.push_back(
        Number(path, params[i], "cut_time.curve.params[" + std::to_string(i) + "]"));
  CheckParamCount(*source, YamlWhere(path, params, "cut_time.curve.params"));
}

}  // namespace

namespace {
Scene ReadScene(const std::string& path);
}  // namespace

Scene LoadScene(const std::string& path) {
  return WithYamlErrors(path, [&] { return ReadScene(path); });
}

namespace {

Scene ReadScene(const std::string& path) {
  const YAML::Node root = LoadYamlMap(path);
  CheckYamlKeys(path, root, "",
                {"seed", "params", "tuned_params", "gantry", "plant", "cut_time", "fruit"});
  Scene scene;
  scene.path = path;
  const fs::path dir = fs::path(path).parent_path();
  if (root["seed"])
    scene.seed = YamlAs<uint64_t>(path, root["seed"], "seed", "a non-negative integer");
  if (!root["params"])
    throw InputError(InFile(path), "missing 'params' (the baseline parameter file)");
  scene.params_path = Resolve(dir, YamlAs<std::string>(path, root["params"], "params", "a path"));
  if (root["tuned_params"]) {
    scene.tuned_params_path =
        Resolve(dir, YamlAs<std::string>(path, root["tuned_params"], "tuned_params", "a path"));
  }

  // The plant's axes are the machine's as the controller profiles them
  // (controller/config.h) unless the scene models other ones.
  float speed[3], accel[3];
  for (int a = 0; a < 3; ++a) {
    speed[a] = controller::config::kGantryMaxSpeedMmS[a];
    accel[a] = controller::config::kGantryMaxAccelMmS2[a];
  }
  const YAML::Node gantry = root["gantry"] ? root["gantry"] : YAML::Node(YAML::NodeType::Map);
  if (!gantry.IsMap())
    throw InputError(YamlWhere(path, gantry, "gantry"), "expected a map for 'gantry'");
  CheckYamlKeys(path, gantry, "gantry.",
                {"max_speed_mm_s", "max_accel_mm_s2", "start_mm", "in_position_tolerance_mm"});
  if (gantry["max_speed_mm_s"])
    Triple(path, gantry["max_speed_mm_s"], "gantry.max_speed_mm_s", true, speed);
  if (gantry["max_accel_mm_s2"])
    Triple(path, gantry["max_accel_mm_s2"], "gantry.max_accel_mm_s2", true, accel);
  for (int a = 0; a < 3; ++a) scene.plant.axes[a] = {speed[a], accel[a]};
  if (gantry["start_mm"])
    Triple(path, gantry["start_mm"], "gantry.start_mm", false, scene.plant.start_mm);
  if (gantry["in_position_tolerance_mm"]) {
    scene.plant.in_position_tolerance_mm = static_cast<float>(
        Positive(path, gantry["in_position_tolerance_mm"], "gantry.in_position_tolerance_mm"));
  }

  if (const YAML::Node p = root["plant"]) {
    // The plant constants a scene may set: key, field, and whether it must be positive.
    struct PlantKey {
      const char* key;
      float plant::Config::*field;
      bool positive;
    };
    static constexpr PlantKey kPlantKeys[] = {
        {"fall_height_mm", &plant::Config::fall_height_mm, true},
        {"fruit_length_mm", &plant::Config::fruit_length_mm, true},
        {"servo_speed_deg_s", &plant::Config::servo_speed_deg_s, true},
        {"lens_start_mm", &plant::Config::lens_start_mm, false},
        {"trapper_capture_mm", &plant::Config::trapper_capture_mm, true},
        {"depth_capture_mm", &plant::Config::depth_capture_mm, true},
        {"cut_clearance_mm", &plant::Config::cut_clearance_mm, false},
        {"stem_length_mm", &plant::Config::stem_length_mm, true},
    };
    std::set<std::string> keys;
    for (const PlantKey& k : kPlantKeys) keys.insert(k.key);
    CheckYamlKeys(path, p, "plant.", keys);
    for (const PlantKey& k : kPlantKeys) {
      if (!p[k.key]) continue;
      const std::string name = std::string("plant.") + k.key;
      scene.plant.*k.field = static_cast<float>(k.positive ? Positive(path, p[k.key], name)
                                                           : Number(path, p[k.key], name));
    }
    if (scene.plant.stem_length_mm <= scene.plant.cut_clearance_mm) {
      const YAML::Node at = p["stem_length_mm"] ? p["stem_length_mm"] : p["cut_clearance_mm"];
      throw InputError(YamlWhere(path, at, "plant.stem_length_mm"),
                       "plant.stem_length_mm must exceed plant.cut_clearance_mm (the stem reaches "
                       "above the calyx)");
    }
  }

  const YAML::Node c = root["cut_time"];
  if (!c || !c.IsMap())
    throw InputError(InFile(path), "missing 'cut_time' (where the stems' cut times come from)");
  CheckYamlKeys(path, c, "cut_time.",
                {"reference_s", "reference_spot_diameter_mm", "reference_stem_diameter_mm",
                 "log_sd", "curve"});
  for (const char* key :
       {"reference_s", "reference_spot_diameter_mm", "reference_stem_diameter_mm"}) {
    if (!c[key])
      throw InputError(YamlWhere(path, c, "cut_time"),
                       std::string("missing 'cut_time.") + key + "'");
  }
  scene.cut_time.reference_s = Positive(path, c["reference_s"], "cut_time.reference_s");
  scene.cut_time.reference_spot_diameter_mm =
      Positive(path, c["reference_spot_diameter_mm"], "cut_time.reference_spot_diameter_mm");
  scene.cut_time.reference_stem_diameter_mm =
      Positive(path, c["reference_stem_diameter_mm"], "cut_time.reference_stem_diameter_mm");
  if (c["log_sd"]) {
    scene.cut_time.log_sd = Number(path, c["log_sd"], "cut_time.log_sd");
    if (scene.cut_time.log_sd < 0.0)
      throw InputError(YamlWhere(path, c["log_sd"], "cut_time.log_sd"), "expected log_sd ≥ 0");
  }
  if (c["curve"] && c["curve"].IsMap()) {
    ReadInlineCurve(path, c["curve"], &scene.cut_time);
  } else if (c["curve"]) {
    scene.cut_time.curve_path = Resolve(
        dir, YamlAs<std::string>(path, c["curve"], "cut_time.curve", "a path or {model, params}"));
    LoadCurveFile(path, c["curve"], &scene.cut_time);
  }

  const YAML::Node fruit = root["fruit"];
  if (!fruit || !fruit.IsSequence() || fruit.size() == 0) {
    throw InputError(
        InFile(path),
        "missing 'fruit' (a list of {x_mm, y_mm, z_bottom_mm, z_top_mm, stem_diameter_mm})");
  }
  if (fruit.size() > plant::kMaxFruit) {
    throw InputError(YamlWhere(path, fruit, "fruit"),
                     "at most " + std::to_string(plant::kMaxFruit) +
                         " fruit per run (the controller's target capacity), got " +
                         std::to_string(fruit.size()));
  }
  for (size_t i = 0; i < fruit.size(); ++i) {
    const std::string key = "fruit[" + std::to_string(i) + "]";
    const YAML::Node f = fruit[i];
    if (!f.IsMap())
      throw InputError(YamlWhere(path, f, key), "expected a mapping for '" + key + "'");
    CheckYamlKeys(path, f, key + ".",
                  {"x_mm", "y_mm", "z_bottom_mm", "z_top_mm", "stem_diameter_mm"});
    for (const char* k : {"x_mm", "y_mm", "z_bottom_mm", "z_top_mm", "stem_diameter_mm"}) {
      if (!f[k]) throw InputError(YamlWhere(path, f, key), "missing '" + key + "." + k + "'");
    }
    SceneFruit sf;
    sf.target.x_mm = static_cast<float>(Number(path, f["x_mm"], key + ".x_mm"));
    sf.target.y_mm = static_cast<float>(Number(path, f["y_mm"], key + ".y_mm"));
    sf.target.z_bottom_mm =
        static_cast<float>(Number(path, f["z_bottom_mm"], key + ".z_bottom_mm"));
    sf.target.z_top_mm = static_cast<float>(Number(path, f["z_top_mm"], key + ".z_top_mm"));
    if (!(sf.target.z_top_mm > sf.target.z_bottom_mm)) {
      throw InputError(YamlWhere(path, f["z_top_mm"], key + ".z_top_mm"),
                       "expected z_top_mm above z_bottom_mm");
    }
    sf.stem_diameter_mm = Positive(path, f["stem_diameter_mm"], key + ".stem_diameter_mm");
    scene.fruit.push_back(sf);
  }
  return scene;
}

}  // namespace

}  // namespace stemcut::sim
