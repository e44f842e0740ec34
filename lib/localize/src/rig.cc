#include "stemcut/localize/rig.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <cmath>

#include "stemcut/core/error.h"
#include "stemcut/core/yaml_input.h"

namespace stemcut::localize {

RigidTransform RigidTransform::Inverse() const {
  RigidTransform inv;
  inv.rotation = rotation.transpose();
  inv.translation = -(inv.rotation * translation);
  return inv;
}

RigidTransform RigidTransform::Compose(const RigidTransform& other) const {
  RigidTransform out;
  out.rotation = rotation * other.rotation;
  out.translation = rotation * other.translation + translation;
  return out;
}

bool IsRotation(const Eigen::Matrix3d& rotation, std::string* error) {
  if (!rotation.allFinite()) {
    *error = "the rotation has a non-finite entry";
    return false;
  }
  const double orthogonality =
      (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  const double det = rotation.determinant();
  if (orthogonality > kRigidTolerance) {
    *error = fmt::format(
        "the rotation is not orthonormal: max |RᵀR − I| = {:.3g} (tolerance {:g}); a transform "
        "with scale or shear is not rigid",
        orthogonality, kRigidTolerance);
    return false;
  }
  if (std::fabs(det - 1.0) > kRigidTolerance) {
    *error = fmt::format(
        "the rotation has determinant {:.6g}, expected +1 (a reflection is not a rigid motion)",
        det);
    return false;
  }
  return true;
}

namespace {

std::vector<double> Numbers(const std::string& path, const YAML::Node& node, const std::string& key,
                            size_t count) {
  if (!node.IsSequence() || node.size() != count) {
    throw InputError(YamlWhere(path, node, key),
                     fmt::format("expected a list of {} numbers for '{}'", count, key));
  }
  std::vector<double> out;
  for (size_t i = 0; i < count; ++i) {
    const double v = YamlAs<double>(path, node[i], key, "a number");
    if (!std::isfinite(v))
      throw InputError(YamlWhere(path, node[i], key), "expected a finite number for '" + key + "'");
    out.push_back(v);
  }
  return out;
}

// An N × N matrix written as a list of rows. Fixed-size: no heap (a
// dynamic-size Eigen matrix would be freed by code compiled differently
// from the static Ceres the tests link, under the sanitizers).
template <int N>
Eigen::Matrix<double, N, N> Matrix(const std::string& path, const YAML::Node& node,
                                   const std::string& key) {
  if (!node.IsSequence() || node.size() != static_cast<size_t>(N)) {
    throw InputError(
        YamlWhere(path, node, key),
        fmt::format("expected a {}×{} matrix (a list of {} rows) for '{}'", N, N, N, key));
  }
  Eigen::Matrix<double, N, N> m;
  for (int r = 0; r < N; ++r) {
    const std::vector<double> row =
        Numbers(path, node[r], fmt::format("{}[{}]", key, r), static_cast<size_t>(N));
    for (int c = 0; c < N; ++c) m(r, c) = row[static_cast<size_t>(c)];
  }
  return m;
}

void CheckRotation(const std::string& path, const YAML::Node& node, const std::string& key,
                   const Eigen::Matrix3d& r) {
  std::string error;
  if (!IsRotation(r, &error)) throw InputError(YamlWhere(path, node, key), error);
}

// base_from_camera: {rotation, translation_m} or {matrix}.
RigidTransform ReadCameraTransform(const std::string& path, const YAML::Node& node,
                                   const std::string& key) {
  if (!node || !node.IsMap()) {
    throw InputError(YamlWhere(path, node, key),
                     "expected '" + key + "' with rotation and translation_m, or matrix");
  }
  CheckYamlKeys(path, node, key + ".", {"rotation", "translation_m", "matrix"});
  RigidTransform t;
  if (node["matrix"]) {
    if (node["rotation"] || node["translation_m"]) {
      throw InputError(YamlWhere(path, node, key),
                       "give matrix, or rotation and translation_m, not both");
    }
    const Eigen::Matrix4d m = Matrix<4>(path, node["matrix"], key + ".matrix");
    if (m(3, 0) != 0.0 || m(3, 1) != 0.0 || m(3, 2) != 0.0 || m(3, 3) != 1.0) {
      throw InputError(YamlWhere(path, node["matrix"], key + ".matrix"),
                       "expected the bottom row 0 0 0 1 (a rigid transform)");
    }
    t.rotation = m.topLeftCorner<3, 3>();
    t.translation = m.topRightCorner<3, 1>();
    CheckRotation(path, node["matrix"], key + ".matrix", t.rotation);
    return t;
  }
  if (!node["rotation"] || !node["translation_m"]) {
    throw InputError(YamlWhere(path, node, key), "expected rotation and translation_m, or matrix");
  }
  t.rotation = Matrix<3>(path, node["rotation"], key + ".rotation");
  CheckRotation(path, node["rotation"], key + ".rotation", t.rotation);
  const std::vector<double> v = Numbers(path, node["translation_m"], key + ".translation_m", 3);
  t.translation = Eigen::Vector3d(v[0], v[1], v[2]);
  return t;
}

std::string Row(const Eigen::Matrix3d& m, int r) {
  return fmt::format("[{}, {}, {}]", m(r, 0), m(r, 1), m(r, 2));
}

}  // namespace

Rig ReadRig(const std::string& path) {
  const YAML::Node root = LoadYamlMap(path);
  CheckYamlKeys(path, root, "", {"cameras", "gantry_from_base"});
  Rig rig;
  rig.source = path;
  const YAML::Node cams = root["cameras"];
  if (!cams || !cams.IsSequence() || cams.size() == 0) {
    throw InputError(InFile(path), "expected 'cameras': a list of {name, base_from_camera}");
  }
  for (size_t i = 0; i < cams.size(); ++i) {
    const std::string key = fmt::format("cameras[{}]", i);
    const YAML::Node c = cams[i];
    if (!c.IsMap())
      throw InputError(YamlWhere(path, c, key), "expected a mapping for '" + key + "'");
    CheckYamlKeys(path, c, key + ".", {"name", "base_from_camera"});
    RigCamera cam;
    cam.name = c["name"] ? YamlAs<std::string>(path, c["name"], key + ".name", "a name")
                         : fmt::format("cam{}", i + 1);
    for (const auto& other : rig.cameras) {
      if (other.name == cam.name)
        throw InputError(YamlWhere(path, c, key), "two cameras are named '" + cam.name + "'");
    }
    cam.base_from_camera =
        ReadCameraTransform(path, c["base_from_camera"], key + ".base_from_camera");
    rig.cameras.push_back(cam);
  }
  const YAML::Node g = root["gantry_from_base"];
  if (!g || !g.IsMap()) {
    throw InputError(
        InFile(path),
        "expected 'gantry_from_base' with rotation and translation_mm (base m → gantry mm)");
  }
  CheckYamlKeys(path, g, "gantry_from_base.", {"rotation", "translation_mm", "scale"});
  if (!g["rotation"] || !g["translation_mm"]) {
    throw InputError(YamlWhere(path, g, "gantry_from_base"),
                     "expected rotation and translation_mm");
  }
  rig.gantry_from_base.rotation = Matrix<3>(path, g["rotation"], "gantry_from_base.rotation");
  CheckRotation(path, g["rotation"], "gantry_from_base.rotation", rig.gantry_from_base.rotation);
  const std::vector<double> v =
      Numbers(path, g["translation_mm"], "gantry_from_base.translation_mm", 3);
  rig.gantry_from_base.translation = Eigen::Vector3d(v[0], v[1], v[2]);
  if (g["scale"]) {
    const double scale = YamlAs<double>(path, g["scale"], "gantry_from_base.scale", "a number");
    if (scale != Rig::kMmPerM) {
      throw InputError(
          YamlWhere(path, g["scale"], "gantry_from_base.scale"),
          fmt::format("expected scale 1000 (base metres to gantry millimetres), got {}", scale));
    }
  }
  return rig;
}

std::string RigYaml(const Rig& rig) {
  std::string out =
      "# Camera rig: each camera's pose in the harvester base frame (base_from_camera, metres) and "
      "the base\n"
      "# frame in the gantry frame (gantry_from_base: gantry_mm = 1000 * rotation * base_m + "
      "translation_mm).\n"
      "cameras:\n";
  for (const RigCamera& c : rig.cameras) {
    const RigidTransform& t = c.base_from_camera;
    out += fmt::format(
        "  - name: {}\n    base_from_camera:\n      rotation: [{}, {}, {}]\n      translation_m: "
        "[{}, {}, {}]\n",
        c.name, Row(t.rotation, 0), Row(t.rotation, 1), Row(t.rotation, 2), t.translation.x(),
        t.translation.y(), t.translation.z());
  }
  const RigidTransform& g = rig.gantry_from_base;
  out += fmt::format(
      "gantry_from_base:\n  rotation: [{}, {}, {}]\n  translation_mm: [{}, {}, {}]\n  scale: "
      "1000\n",
      Row(g.rotation, 0), Row(g.rotation, 1), Row(g.rotation, 2), g.translation.x(),
      g.translation.y(), g.translation.z());
  return out;
}

}  // namespace stemcut::localize
