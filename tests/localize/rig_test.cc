// The rig: transforms checked against values computed by hand, every way a
// transform can fail to be rigid refused with its line, and the shipped rig.
#include "stemcut/localize/rig.h"

#include <gtest/gtest.h>

#include <cmath>

#include "stemcut/synth/rgbd_scene.h"
#include "test_util.h"

namespace stemcut::localize {
namespace {

using namespace stemcut::testing;  // ScratchDir, ReadText, WriteText, ...

const char* kGantry =
    "gantry_from_base:\n  rotation: [[1, 0, 0], [0, 0, 1], [0, -1, 0]]\n  translation_mm: [231, "
    "-450, 196]\n";

TEST(LocalizeRig, HandComputedTransforms) {
  const auto dir = ScratchDir("localize_rig_hand");
  // cam1: 90° about z, then (0.1, 0.2, 0.3): camera x → base y. cam2: the
  // same motion as a 4×4 matrix.
  const std::string path = WriteText(
      dir / "rig.yaml",
      std::string(
          "cameras:\n"
          "  - name: left\n    base_from_camera:\n"
          "      rotation: [[0, -1, 0], [1, 0, 0], [0, 0, 1]]\n"
          "      translation_m: [0.1, 0.2, 0.3]\n"
          "  - base_from_camera:\n"
          "      matrix: [[0, -1, 0, 0.1], [1, 0, 0, 0.2], [0, 0, 1, 0.3], [0, 0, 0, 1]]\n") +
          kGantry);
  const Rig rig = ReadRig(path);
  ASSERT_EQ(rig.cameras.size(), 2u);
  EXPECT_EQ(rig.cameras[0].name, "left");
  EXPECT_EQ(rig.cameras[1].name, "cam2");  // unnamed: by position
  for (const RigCamera& c : rig.cameras) {
    // (1, 2, 3) in the camera: rotated to (−2, 1, 3), moved to (−1.9, 1.2, 3.3).
    const Eigen::Vector3d p = c.base_from_camera.Apply({1.0, 2.0, 3.0});
    EXPECT_NEAR(p.x(), -1.9, 1e-15);
    EXPECT_NEAR(p.y(), 1.2, 1e-15);
    EXPECT_NEAR(p.z(), 3.3, 1e-15);
    const Eigen::Vector3d back = c.base_from_camera.Inverse().Apply(p);
    EXPECT_NEAR((back - Eigen::Vector3d(1, 2, 3)).norm(), 0.0, 1e-15);
  }
  // Base (0.01, 0.02, 0.6) m: gantry x = 10 + 231, y = 600 − 450, z = −20 + 196 mm.
  const Eigen::Vector3d g = rig.GantryFromBase({0.01, 0.02, 0.6});
  EXPECT_NEAR(g.x(), 241.0, 1e-12);
  EXPECT_NEAR(g.y(), 150.0, 1e-12);
  EXPECT_NEAR(g.z(), 176.0, 1e-12);
  EXPECT_NEAR((rig.BaseFromGantry(g) - Eigen::Vector3d(0.01, 0.02, 0.6)).norm(), 0.0, 1e-15);
  // Compose: first cam1, then its inverse, is the identity.
  const RigidTransform id =
      rig.cameras[0].base_from_camera.Inverse().Compose(rig.cameras[0].base_from_camera);
  EXPECT_NEAR((id.rotation - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-15);
  EXPECT_NEAR(id.translation.norm(), 0.0, 1e-15);
}

TEST(LocalizeRig, TransformsThatAreNotRigidAreRefusedWithTheirLine) {
  const auto dir = ScratchDir("localize_rig_bad");
  const struct {
    const char* name;
    std::string camera;  // the base_from_camera block
    std::string expected;
  } cases[] = {
      {"scaled",
       "      rotation: [[1.01, 0, 0], [0, 1, 0], [0, 0, 1]]\n      translation_m: [0, 0, 0]\n",
       ":4 (cameras[0].base_from_camera.rotation): the rotation is not orthonormal: max |RᵀR − I| "
       "= 0.0201 (tolerance 0.0001); a transform with scale or shear is not rigid"},
      {"sheared",
       "      rotation: [[1, 0.05, 0], [0, 1, 0], [0, 0, 1]]\n      translation_m: [0, 0, 0]\n",
       ":4 (cameras[0].base_from_camera.rotation): the rotation is not orthonormal: max |RᵀR − I| "
       "= 0.05 (tolerance 0.0001); a transform with scale or shear is not rigid"},
      {"reflected",
       "      rotation: [[-1, 0, 0], [0, 1, 0], [0, 0, 1]]\n      translation_m: [0, 0, 0]\n",
       ":4 (cameras[0].base_from_camera.rotation): the rotation has determinant -1, expected +1 (a "
       "reflection is not a rigid motion)"},
      {"projective", "      matrix: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0.1, 1]]\n",
       ":4 (cameras[0].base_from_camera.matrix): expected the bottom row 0 0 0 1 (a rigid "
       "transform)"},
      {"not_finite",
       "      rotation: [[1, 0, 0], [0, 1, 0], [0, 0, .nan]]\n      translation_m: [0, 0, 0]\n",
       ":4 (cameras[0].base_from_camera.rotation[2]): expected a finite number for "
       "'cameras[0].base_from_camera.rotation[2]'"},
      {"short", "      rotation: [[1, 0, 0], [0, 1, 0]]\n      translation_m: [0, 0, 0]\n",
       ":4 (cameras[0].base_from_camera.rotation): expected a 3×3 matrix (a list of 3 rows) for "
       "'cameras[0].base_from_camera.rotation'"},
  };
  for (const auto& c : cases) {
    const std::string path =
        WriteText(dir / (std::string(c.name) + ".yaml"),
                  "cameras:\n  - name: cam1\n    base_from_camera:\n" + c.camera + kGantry);
    EXPECT_EQ(InputErrorMessage([&] { ReadRig(path); }), path + c.expected) << c.name;
  }
  const std::string scale =
      WriteText(dir / "scale.yaml",
                std::string("cameras:\n  - base_from_camera:\n      rotation: [[1, 0, 0], [0, 1, "
                            "0], [0, 0, 1]]\n      translation_m: [0, 0, 0]\n") +
                    kGantry + "  scale: 1\n");
  EXPECT_EQ(InputErrorMessage([&] { ReadRig(scale); }),
            scale +
                ":8 (gantry_from_base.scale): expected scale 1000 (base metres to gantry "
                "millimetres), got 1");
  // Within the tolerance: five decimals of a 30° rotation are rigid enough.
  const std::string five = WriteText(
      dir / "five.yaml", std::string("cameras:\n  - base_from_camera:\n      rotation: [[0.86603, "
                                     "-0.5, 0], [0.5, 0.86603, 0], [0, 0, 1]]\n"
                                     "      translation_m: [0, 0, 0]\n") +
                             kGantry);
  EXPECT_NO_THROW(ReadRig(five));
  // A camera without its transform (found by the parsers' fuzz target: the
  // missing key's node escaped as an internal error).
  const std::string missing =
      WriteText(dir / "missing.yaml", std::string("cameras:\n  - name: cam1\n") + kGantry);
  EXPECT_EQ(InputErrorMessage([&] { ReadRig(missing); }),
            missing +
                " (cameras[0].base_from_camera): expected 'cameras[0].base_from_camera' with "
                "rotation and translation_m, or matrix");
}

TEST(LocalizeRig, TheShippedRigIsTheSyntheticScenesRigAndRoundTrips) {
  const Rig shipped = ReadRig(SourcePath("data/localize/rig.yaml"));
  const Rig synthetic = synth::DefaultRig();
  ASSERT_EQ(shipped.cameras.size(), synthetic.cameras.size());
  for (size_t k = 0; k < shipped.cameras.size(); ++k) {
    EXPECT_EQ(shipped.cameras[k].name, synthetic.cameras[k].name);
    EXPECT_EQ(shipped.cameras[k].base_from_camera.rotation,
              synthetic.cameras[k].base_from_camera.rotation);
    EXPECT_EQ(shipped.cameras[k].base_from_camera.translation,
              synthetic.cameras[k].base_from_camera.translation);
  }
  EXPECT_EQ(shipped.gantry_from_base.rotation, synthetic.gantry_from_base.rotation);
  EXPECT_EQ(shipped.gantry_from_base.translation, synthetic.gantry_from_base.translation);
  // The paper's workspace window lies over the shipped scene's row: its
  // middle at base (0, 0, 0.6) m is gantry (231, 150, 196) mm, and the row's
  // first and last fruit (x 40 and 422 mm) are inside x ±0.3 m.
  EXPECT_EQ(shipped.GantryFromBase({0, 0, 0.6}), Eigen::Vector3d(231, 150, 196));
  EXPECT_GT(shipped.BaseFromGantry({40 - 15, 150, 200}).x(), -0.3);
  EXPECT_LT(shipped.BaseFromGantry({422 + 15, 150, 200}).x(), 0.3);
  // Each camera looks 12° in towards the middle (its z axis turned about base y).
  EXPECT_NEAR(std::atan2(synthetic.cameras[0].base_from_camera.rotation(0, 2),
                         synthetic.cameras[0].base_from_camera.rotation(2, 2)) *
                  180 / M_PI,
              12.0, 1e-12);
  const auto dir = ScratchDir("localize_rig_round_trip");
  const std::string path = WriteText(dir / "rig.yaml", RigYaml(synthetic));
  const Rig back = ReadRig(path);
  EXPECT_EQ(back.cameras[1].base_from_camera.rotation,
            synthetic.cameras[1].base_from_camera.rotation);
  EXPECT_EQ(back.gantry_from_base.translation, synthetic.gantry_from_base.translation);
}

}  // namespace
}  // namespace stemcut::localize
