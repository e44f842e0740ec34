// The localized targets as a harvest scene for `stemcut sim` (the keys of
// data/sim/scene.yaml): the machine's sections (seed, gantry, plant,
// cut_time) and parameter paths come from a template scene, with every path
// rewritten relative to the new file; the fruit are the targets, each with
// one stem diameter.
#pragma once

#include <string>
#include <vector>

#include "stemcut/controller/controller.h"

namespace stemcut::localize {

struct SimSceneOptions {
  // The scene whose machine sections and parameter files the new one takes.
  std::string template_scene = "data/sim/scene.yaml";
  // How the new scene's comment names the template ("" = template_scene).
  std::string template_name;
  // Every fruit's stem diameter, mm: the camera cannot see it; 2.24 mm is
  // the mean stem of the paper's Tables I–III, the shipped scene's reference.
  double stem_diameter_mm = 2.24;

  bool Validate(std::string* error) const;
};

// The scene's YAML text for a file at `out_path` (paths are made relative to
// its directory). Throws InputError when the template cannot be read.
std::string SimSceneYaml(const std::vector<controller::Target>& targets,
                         const std::string& out_path, const SimSceneOptions& options);

}  // namespace stemcut::localize
