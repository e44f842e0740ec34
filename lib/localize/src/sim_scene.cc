#include "stemcut/localize/sim_scene.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>

#include "stemcut/core/error.h"
#include "stemcut/core/yaml_input.h"

namespace stemcut::localize {

namespace fs = std::filesystem;

bool SimSceneOptions::Validate(std::string* error) const {
  if (template_scene.empty()) {
    *error =
        "a template scene is needed (its parameter files, gantry, plant and cut-time sections)";
    return false;
  }
  if (!(stem_diameter_mm > 0.0 && stem_diameter_mm <= 10.0)) {
    *error = "the stem diameter must be in (0, 10] mm";
    return false;
  }
  return true;
}

namespace {

// A path written in the template (relative to it) as a path relative to `out_dir`.
std::string Rebase(const std::string& template_path, const YAML::Node& node, const std::string& key,
                   const fs::path& out_dir) {
  const std::string value = YamlAs<std::string>(template_path, node, key, "a path");
  const fs::path resolved =
      fs::absolute(fs::path(template_path).parent_path() / value).lexically_normal();
  return fs::relative(resolved, fs::absolute(out_dir)).generic_string();
}

void Emit(YAML::Emitter& out, const YAML::Node& node) {
  out << node;
}

}  // namespace

std::string SimSceneYaml(const std::vector<controller::Target>& targets,
                         const std::string& out_path, const SimSceneOptions& options) {
  std::string error;
  if (!options.Validate(&error)) throw InputError(error);
  const std::string& tpl = options.template_scene;
  const YAML::Node root = LoadYamlMap(tpl);
  CheckYamlKeys(tpl, root, "",
                {"seed", "params", "tuned_params", "gantry", "plant", "cut_time", "fruit"});
  const fs::path out_dir =
      fs::path(out_path).parent_path().empty() ? fs::path(".") : fs::path(out_path).parent_path();
  for (const char* key : {"params", "cut_time"}) {
    if (!root[key])
      throw InputError(InFile(tpl), std::string("the template scene has no '") + key + "'");
  }
  std::string text = fmt::format(
      "# A harvest scene for `stemcut sim`: the fruit are the targets `stemcut localize` found "
      "(gantry frame,\n"
      "# mm), each with a {} mm stem (the camera does not see stems); the machine sections and "
      "parameter\n"
      "# files are those of {}.\n",
      options.stem_diameter_mm, options.template_name.empty() ? tpl : options.template_name);
  YAML::Emitter out;
  out << YAML::BeginMap;
  if (root["seed"]) out << YAML::Key << "seed" << YAML::Value << root["seed"];
  out << YAML::Key << "params" << YAML::Value << Rebase(tpl, root["params"], "params", out_dir);
  if (root["tuned_params"]) {
    out << YAML::Key << "tuned_params" << YAML::Value
        << Rebase(tpl, root["tuned_params"], "tuned_params", out_dir);
  }
  if (root["gantry"]) {
    out << YAML::Key << "gantry" << YAML::Value;
    Emit(out, root["gantry"]);
  }
  if (root["plant"]) {
    out << YAML::Key << "plant" << YAML::Value;
    Emit(out, root["plant"]);
  }
  YAML::Node cut = YAML::Clone(root["cut_time"]);
  if (cut.IsMap() && cut["curve"] && cut["curve"].IsScalar())  // a path, not {model, params}
    cut["curve"] = Rebase(tpl, root["cut_time"]["curve"], "cut_time.curve", out_dir);
  out << YAML::Key << "cut_time" << YAML::Value;
  Emit(out, cut);
  out << YAML::Key << "fruit" << YAML::Value << YAML::BeginSeq;
  for (const controller::Target& t : targets) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "x_mm" << YAML::Value << fmt::format("{}", t.x_mm);
    out << YAML::Key << "y_mm" << YAML::Value << fmt::format("{}", t.y_mm);
    out << YAML::Key << "z_bottom_mm" << YAML::Value << fmt::format("{}", t.z_bottom_mm);
    out << YAML::Key << "z_top_mm" << YAML::Value << fmt::format("{}", t.z_top_mm);
    out << YAML::Key << "stem_diameter_mm" << YAML::Value
        << fmt::format("{}", options.stem_diameter_mm);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  if (!out.good()) throw std::runtime_error("writing the scene YAML failed: " + out.GetLastError());
  return text + out.c_str() + "\n";
}

}  // namespace stemcut::localize
