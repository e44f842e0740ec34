// The camera rig: where each camera sits in the harvester's base frame, and
// where the base frame sits in the gantry frame the controller works in.
// Transforms are named target_from_source: base_from_camera maps a point in
// the camera frame (metres) to the base frame (metres).
//
// Rig file (YAML), cameras in the order their data is given:
//
//   cameras:
//     - name: cam1
//       base_from_camera:
//         rotation: [[r00, r01, r02], [r10, r11, r12], [r20, r21, r22]]
//         translation_m: [x, y, z]
//     - name: cam2
//       base_from_camera:
//         matrix: [[r00, r01, r02, x], [..], [..], [0, 0, 0, 1]]   # or a 4×4
//   gantry_from_base:               # base metres → gantry millimetres
//     rotation: [[...], [...], [...]]
//     translation_mm: [x, y, z]
//     scale: 1000                   # mm per m; optional, must be 1000
//
// A rotation must be orthonormal with determinant +1: every entry of RᵀR − I
// within kRigidTolerance and |det R − 1| within it too, so write rotations to
// five decimals or more. A 4×4 matrix must have the bottom row 0 0 0 1.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace stemcut::localize {

// Largest accepted |(RᵀR − I)_ij| and |det R − 1|.
inline constexpr double kRigidTolerance = 1e-4;

struct RigidTransform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Eigen::Vector3d Apply(const Eigen::Vector3d& p) const { return rotation * p + translation; }
  RigidTransform Inverse() const;
  // this ∘ other: first `other`, then this.
  RigidTransform Compose(const RigidTransform& other) const;
};

// True when `rotation` is a proper rotation within kRigidTolerance; else
// *error says how far it is from one.
bool IsRotation(const Eigen::Matrix3d& rotation, std::string* error);

struct RigCamera {
  std::string name;
  RigidTransform base_from_camera;  // metres → metres
};

struct Rig {
  std::string source;  // the rig file, for messages
  std::vector<RigCamera> cameras;
  // Base frame (m) → gantry frame (mm): gantry = kMmPerM · R · base + translation_mm.
  RigidTransform gantry_from_base;  // rotation and translation (mm); the scale is kMmPerM
  static constexpr double kMmPerM = 1000.0;

  Eigen::Vector3d GantryFromBase(const Eigen::Vector3d& base_m) const {
    return kMmPerM * (gantry_from_base.rotation * base_m) + gantry_from_base.translation;
  }
  Eigen::Vector3d BaseFromGantry(const Eigen::Vector3d& gantry_mm) const {
    return gantry_from_base.rotation.transpose() * (gantry_mm - gantry_from_base.translation) /
           kMmPerM;
  }
};

// Reads and checks a rig file; InputError naming the file, line and key.
Rig ReadRig(const std::string& path);
// The rig as a rig file (full precision, so it reads back the same).
std::string RigYaml(const Rig& rig);

}  // namespace stemcut::localize
