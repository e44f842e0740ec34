// The localization: Algorithm 1's semantics on clouds built by hand (exact
// expected boxes), fruit found against the renderer's ground truth, the
// pixel-grid pass equal to the point-by-point one, every bad input a clear
// error or warning, the targets file, and the chain to a simulated harvest.
#include "stemcut/localize/localize.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "stemcut/core/atomic_file.h"
#include "stemcut/core/random.h"
#include "stemcut/localize/accuracy.h"
#include "stemcut/localize/sim_scene.h"
#include "stemcut/localize/targets.h"
#include "stemcut/paramio/param_files.h"
#include "stemcut/sim/simulate.h"
#include "stemcut/synth/rgbd_scene.h"
#include "test_util.h"

namespace stemcut::localize {
namespace {

namespace fs = std::filesystem;
using namespace stemcut::testing;  // ScratchDir, ReadText, WriteText, ...

// ---------------------------------------------------------------- clouds by hand

// A rig whose one camera is the base frame itself, with the default gantry transform.
Rig IdentityRig() {
  Rig rig = synth::DefaultRig();
  rig.cameras.resize(1);
  rig.cameras[0].base_from_camera = RigidTransform{};
  return rig;
}

ColorPoint P(double x, double y, double z, uint8_t r, uint8_t g, uint8_t b) {
  ColorPoint p;
  p.x = static_cast<float>(x), p.y = static_cast<float>(y), p.z = static_cast<float>(z), p.r = r,
  p.g = g, p.b = b;
  return p;
}

// A block of nx × ny × nz points 2 mm apart from `corner`.
void Block(std::vector<ColorPoint>* out, double x, double y, double z, int nx, int ny, int nz,
           uint8_t r, uint8_t g, uint8_t b) {
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      for (int k = 0; k < nz; ++k)
        out->push_back(P(x + 0.002 * i, y + 0.002 * j, z + 0.002 * k, r, g, b));
    }
  }
}

// Palette points in the paper's palette window whose mean colour is exactly (200, 40, 40).
void Palette(std::vector<ColorPoint>* out, uint8_t r = 200, uint8_t g = 40, uint8_t b = 40) {
  for (int i = 0; i < 40; ++i) {
    const int d = i % 2 ? 10 : -10;
    out->push_back(
        P(-0.085 + 0.0003 * i, 0.102 + 0.0001 * i, 0.32, static_cast<uint8_t>(r + d), g, b));
  }
}

CameraData Cloud(std::vector<ColorPoint> points, const std::string& source = "hand.ply") {
  PointCloud c;
  c.source = source;
  c.width = static_cast<uint32_t>(points.size());
  c.points = std::move(points);
  return {c};
}

TEST(Localize, HandBuiltCloudFollowsAlgorithmOneExactly) {
  std::vector<ColorPoint> pts;
  Palette(&pts);
  // Three red blocks: 10 × 8 × 3 points each, their boxes known exactly.
  Block(&pts, -0.20, -0.01, 0.60, 10, 8, 3, 200, 40, 40);
  Block(&pts, 0.05, -0.03, 0.61, 10, 8, 3, 210, 50, 30);  // within the thresholds (50, 30, 40)
  Block(&pts, 0.15, 0.02, 0.59, 10, 8, 3, 170, 15, 75);   // |ΔR| 30, |ΔG| 25, |ΔB| 35: still red
  Block(&pts, -0.05, 0.0, 0.6, 10, 8, 3, 40, 200, 40);    // green: not red
  Block(&pts, -0.10, 0.0, 0.8, 10, 8, 3, 200, 40, 40);    // red but behind the workspace window
  Block(&pts, 0.0, 0.05, 0.6, 10, 8, 3, 250, 40, 40);  // |ΔR| = r_th exactly: not below it, not red
  Block(&pts, 0.0, 0.10, 0.6, 10, 8, 3, 200, 70, 40);  // |ΔG| = g_th exactly: not red
  pts.push_back(P(0.0, -0.0999, 0.625, 249, 40, 40));  // |ΔR| = 49: red, alone
  LocalizeConfig config;
  config.cluster_min_points = 50;
  const LocalizeResult r = Localize({Cloud(pts)}, IdentityRig(), config, LocalizeOptions{});
  ASSERT_EQ(r.cameras.size(), 1u);
  EXPECT_EQ(r.cameras[0].palette_points, 40u);
  EXPECT_EQ(r.cameras[0].palette_rgb, (std::array<double, 3>{200.0, 40.0, 40.0}));
  EXPECT_EQ(r.cameras[0].red_points, 3u * 240u + 1u);
  EXPECT_EQ(r.dropped_small, 1u);  // the lone point
  ASSERT_EQ(r.clusters.size(), 3u);
  // Ascending base y: the block at y −0.03 first, then −0.01, then 0.02.
  const double corners[3][3] = {{0.05, -0.03, 0.61}, {-0.20, -0.01, 0.60}, {0.15, 0.02, 0.59}};
  for (int k = 0; k < 3; ++k) {
    const FruitCluster& f = r.clusters[static_cast<size_t>(k)];
    EXPECT_EQ(f.points, 240u);
    EXPECT_EQ(f.support, std::vector<size_t>{240u});
    // The box: the float points' extremes.
    EXPECT_EQ(f.box_min_m.x(), static_cast<double>(static_cast<float>(corners[k][0])));
    EXPECT_EQ(f.box_max_m.y(), static_cast<double>(static_cast<float>(corners[k][1] + 0.014)));
    EXPECT_NEAR(f.box_max_m.z(), corners[k][2] + 0.004, 1e-7);
    // Gantry: x = 1000 x + 231, z spans −1000 y + 196 over the box.
    const double cx = (f.box_min_m.x() + f.box_max_m.x()) / 2;
    EXPECT_NEAR(f.target.x_mm, 1000 * cx + 231, 1e-3);
    EXPECT_NEAR(f.target.z_bottom_mm, -1000 * f.box_max_m.y() + 196, 1e-3);
    EXPECT_NEAR(f.target.z_top_mm, -1000 * f.box_min_m.y() + 196, 1e-3);
    EXPECT_TRUE(f.in_travel);
    EXPECT_EQ(f.target_row, k);
  }
  EXPECT_EQ(r.targets.size(), 3u);
  EXPECT_TRUE(r.warnings.empty()) << r.warnings[0];

  // The paper's own centre: the box's.
  config.centre = CentreEstimate::kBox;
  const LocalizeResult b = Localize({Cloud(pts)}, IdentityRig(), config, LocalizeOptions{});
  EXPECT_NEAR(b.clusters[0].centre_m.z(),
              (b.clusters[0].box_min_m.z() + b.clusters[0].box_max_m.z()) / 2, 1e-12);
  // Along the stroke instead: ascending gantry x.
  config.order = HarvestOrder::kGantryX;
  const LocalizeResult o = Localize({Cloud(pts)}, IdentityRig(), config, LocalizeOptions{});
  EXPECT_LT(o.targets[0].x_mm, o.targets[1].x_mm);
  EXPECT_LT(o.targets[1].x_mm, o.targets[2].x_mm);
}

TEST(Localize, TheEquatorFitFindsASpheresCentreFromItsFrontHalf) {
  // The front half (facing the cameras, z ≤ c_z) of a 15 mm sphere sampled
  // every 0.5 mm: the box's centre lies R/2 = 7.5 mm towards the cameras,
  // the equator fit within 0.2 mm of the true centre (its band's own bias).
  std::vector<ColorPoint> pts;
  Palette(&pts);
  const double R = 0.015, cx = 0.02, cy = 0.01, cz = 0.62;
  for (int i = -30; i <= 30; ++i) {
    for (int j = -30; j <= 30; ++j) {
      const double x = 0.0005 * i, y = 0.0005 * j;
      const double h2 = R * R - x * x - y * y;
      if (h2 >= 0) pts.push_back(P(cx + x, cy + y, cz - std::sqrt(h2), 200, 40, 40));
    }
  }
  const LocalizeResult r = Localize({Cloud(pts)}, IdentityRig(), LocalizeConfig{}, {});
  ASSERT_EQ(r.clusters.size(), 1u);
  const FruitCluster& f = r.clusters[0];
  EXPECT_NEAR(f.centre_m.x(), cx, 1e-6);
  EXPECT_NEAR(f.centre_m.y(), cy, 1e-6);
  EXPECT_NEAR(f.centre_m.z(), cz, 2e-4);
  EXPECT_NEAR((f.box_min_m.z() + f.box_max_m.z()) / 2, cz - R / 2, 1e-6);
  // A plate has no curved middle band: the nearest point plus the half width.
  std::vector<ColorPoint> plate;
  Palette(&plate);
  Block(&plate, -0.2, -0.01, 0.6, 12, 2, 1, 200, 40, 40);  // 22 × 2 mm, one layer
  LocalizeConfig few;
  few.cluster_min_points = 10;
  const LocalizeResult p = Localize({Cloud(plate)}, IdentityRig(), few, {});
  ASSERT_EQ(p.clusters.size(), 1u);
  EXPECT_NEAR(p.clusters[0].centre_m.z(), p.clusters[0].box_min_m.z() + 0.011, 1e-7);
}

TEST(Localize, WindowsAreOpenIntervals) {
  std::vector<ColorPoint> pts;
  Palette(&pts);
  LocalizeConfig config;
  config.workspace = {{-0.25, 0.25}, {-0.125, 0.125}, {0.5, 0.75}};  // limits exact in float
  config.cluster_min_points = 1;
  pts.push_back(P(0.25, 0.0, 0.6, 200, 40, 40));          // on the x limit: out
  pts.push_back(P(0.0, -0.125, 0.6, 200, 40, 40));        // on the y limit: out
  pts.push_back(P(0.0, 0.0, 0.5, 200, 40, 40));           // on the z limit: out
  pts.push_back(P(0.2499, 0.1249, 0.7499, 200, 40, 40));  // inside
  const LocalizeResult r = Localize({Cloud(pts)}, IdentityRig(), config, LocalizeOptions{});
  EXPECT_EQ(r.cameras[0].red_points, 1u);
}

TEST(Localize, MoreClustersThanTheControllerTakesAndTargetsOutsideTheTravel) {
  std::vector<ColorPoint> pts;
  Palette(&pts);
  for (int i = 0; i < 10;
       ++i) {  // 40 blocks: 10 along x (gantry x 11–467 mm), 4 down (gantry z 116–270 mm)
    for (int j = 0; j < 4; ++j)
      Block(&pts, -0.22 + 0.05 * i, -0.07 + 0.05 * j, 0.6, 4, 4, 2, 200, 40, 40);
  }
  LocalizeConfig config;
  config.cluster_min_points = 10;
  config.order = HarvestOrder::kGantryX;
  Rig rig = IdentityRig();
  const LocalizeResult r = Localize({Cloud(pts)}, rig, config, LocalizeOptions{});
  EXPECT_EQ(r.clusters.size(), 40u);
  size_t in = 0;
  for (const auto& c : r.clusters) in += c.in_travel;
  EXPECT_EQ(in, 40u);
  ASSERT_EQ(r.targets.size(), controller::config::kMaxTargets);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(
      r.warnings[0].find("8 clusters beyond the controller's 32 targets, not targeted: 33 at ("),
      std::string::npos)
      << r.warnings[0];
  // Move the row 100 mm along the stroke: the first column lands at x < 0.
  rig.gantry_from_base.translation.x() -= 100.0;
  const LocalizeResult shifted = Localize({Cloud(pts)}, rig, config, LocalizeOptions{});
  size_t outside = 0;
  for (const auto& c : shifted.clusters) {
    outside += !c.in_travel;
    EXPECT_EQ(c.in_travel, c.target.x_mm >= 0.0f) << c.target.x_mm;
    if (!c.in_travel) {
      EXPECT_EQ(c.target_row, -1);
    }
  }
  EXPECT_EQ(outside, 8u);  // two columns, at gantry x −89 and −39 mm
  EXPECT_NE(shifted.warnings[0].find("8 clusters outside the gantry's travel"), std::string::npos)
      << shifted.warnings[0];
  for (const auto& t : shifted.targets)
    EXPECT_TRUE(controller::TargetInTravel(t, params::Defaults()));
}

TEST(Localize, BadInputIsAClearErrorOrWarning) {
  const Rig rig = IdentityRig();
  const LocalizeConfig config;
  // Empty, and nothing but NaN.
  EXPECT_EQ(InputErrorMessage([&] { Localize({Cloud({}, "empty.ply")}, rig, config, {}); }),
            "empty.ply: the cloud has no points");
  std::vector<ColorPoint> nans(10, P(NAN, 0, 0, 1, 2, 3));
  EXPECT_EQ(InputErrorMessage([&] { Localize({Cloud(nans, "nan.ply")}, rig, config, {}); }),
            "nan.ply: the cloud has no valid point (every point is NaN or infinite)");
  // No palette in its window.
  std::vector<ColorPoint> pts;
  Block(&pts, -0.2, -0.01, 0.6, 10, 8, 3, 200, 40, 40);
  EXPECT_EQ(InputErrorMessage([&] { Localize({Cloud(pts, "nopal.ply")}, rig, config, {}); }),
            "nopal.ply: 0 points in the palette window x (-0.09, -0.07), y (0.1, 0.11), z (0.3, "
            "0.35) m of the base frame, expected at least 20: is the lever's calibration palette "
            "in view, and is the rig (cam1) right?");
  // A palette of the wrong colour: a warning, and no fruit near that colour.
  std::vector<ColorPoint> green;
  Palette(&green, 40, 190, 40);
  Block(&green, -0.2, -0.01, 0.6, 10, 8, 3, 200, 40, 40);
  const LocalizeResult w = Localize({Cloud(green, "green.ply")}, rig, config, {});
  ASSERT_FALSE(w.warnings.empty());
  EXPECT_EQ(
      w.warnings[0].rfind(
          "cam1 (green.ply): the palette's mean colour (R, G, B) = (40, 190, 40) is not red", 0),
      0u)
      << w.warnings[0];
  EXPECT_TRUE(w.clusters.empty());
  EXPECT_NE(w.warnings.back().find("no fruit found"), std::string::npos);
  // NaN points in an unorganised cloud: skipped with a warning; the answer is the clean cloud's.
  std::vector<ColorPoint> clean;
  Palette(&clean);
  Block(&clean, -0.2, -0.01, 0.6, 10, 8, 3, 200, 40, 40);
  std::vector<ColorPoint> dirty = clean;
  for (int i = 0; i < 7; ++i) dirty.insert(dirty.begin() + 13 * i, P(NAN, NAN, NAN, 200, 40, 40));
  dirty.push_back(P(INFINITY, 0, 0.6, 200, 40, 40));
  const LocalizeResult a = Localize({Cloud(clean)}, rig, config, {});
  const LocalizeResult d = Localize({Cloud(dirty, "dirty.ply")}, rig, config, {});
  ASSERT_EQ(d.warnings.size(), 1u);
  EXPECT_EQ(d.warnings[0], "cam1 (dirty.ply): skipped 8 points with NaN or infinite coordinates");
  ASSERT_EQ(d.targets.size(), 1u);
  EXPECT_EQ(d.targets[0].x_mm, a.targets[0].x_mm);
  EXPECT_EQ(d.targets[0].z_top_mm, a.targets[0].z_top_mm);
  // The rig has one camera: two given is an error.
  EXPECT_EQ(InputErrorMessage([&] {
              Localize({Cloud(clean), Cloud(clean)}, rig, config, {});
            }),
            "synthetic default rig: the rig has 1 camera, but 2 were given");
  // Settings that make no sense.
  LocalizeConfig bad;
  bad.workspace.x = {0.3, -0.3};
  EXPECT_EQ(InputErrorMessage([&] { Localize({Cloud(clean)}, rig, bad, {}); }),
            "workspace_x_m: expected finite limits [lo, hi] with lo < hi");
}

// ---------------------------------------------------------------- rendered scenes

synth::RenderedScene Render(const std::vector<synth::SynthFruit>& fruit, synth::Lighting lighting,
                            uint64_t seed, int width = 640, int height = 360) {
  synth::RgbdSceneOptions o;
  o.fruit = fruit;
  o.lighting = lighting;
  o.seed = seed;
  o.width = width, o.height = height;
  return synth::RenderRgbdScene(o, synth::DefaultRig());
}

std::vector<CameraData> Frames(const synth::RenderedScene& s) {
  std::vector<CameraData> out;
  for (const auto& f : s.frames) out.push_back({f});
  return out;
}

TEST(Localize, RenderedScenesUnderEveryLightFindTheRipeFruitWithinFiveMillimetres) {
  for (const synth::LightingPreset& preset : synth::kLightingPresets) {
    const auto fruit = synth::RandomFruitRow(77, 6, 3);
    ASSERT_EQ(fruit.size(), 9u);
    const synth::RenderedScene scene = Render(fruit, preset.lighting, 77);
    const LocalizeResult r = Localize(Frames(scene), synth::DefaultRig(), LocalizeConfig{}, {});
    EXPECT_EQ(r.clusters.size(), 6u) << preset.name;
    const SceneScore s = ScoreScene(scene.truth, r);
    EXPECT_EQ(s.true_positives, 6u) << preset.name;
    EXPECT_EQ(s.false_positives, 0u) << preset.name;
    for (double e : s.centre_error_mm) EXPECT_LT(e, 5.0) << preset.name;
    for (const FruitCluster& c : r.clusters) {
      EXPECT_GT(c.support[0], 50u) << preset.name;  // both cameras see every fruit
      EXPECT_GT(c.support[1], 50u) << preset.name;
    }
    // Each palette reference is a red, different per camera (each has its own gains).
    EXPECT_GT(r.cameras[0].palette_rgb[0], 2 * r.cameras[0].palette_rgb[1]) << preset.name;
    EXPECT_NE(r.cameras[0].palette_rgb, r.cameras[1].palette_rgb);
  }
}

TEST(Localize, ThePixelGridPassGivesThePointByPointAnswerBitForBit) {
  const synth::RenderedScene scene =
      Render(synth::RandomFruitRow(5, 5, 2), synth::Lighting::kLowIndoor, 5);
  const Rig rig = synth::DefaultRig();
  const auto dir = ScratchDir("localize_passes_agree");
  std::vector<CameraData> clouds, plys;
  for (size_t k = 0; k < scene.frames.size(); ++k) {
    const PointCloud c = FrameToCloud(scene.frames[k]);
    clouds.push_back({c});
    const std::string path = (dir / (std::to_string(k) + ".ply")).string();
    WriteFileAtomic(path, PlyBytes(c, PlyEncoding::kBinaryLittleEndian));
    plys.push_back(ReadCamera(path));
  }
  LocalizeOptions keep;
  keep.keep_points = true;
  LocalizeOptions two;
  two.jobs = 2;
  const LocalizeResult grid = Localize(Frames(scene), rig, LocalizeConfig{}, keep);
  for (const auto& [name, r] :
       {std::pair{"organised clouds", Localize(clouds, rig, LocalizeConfig{}, keep)},
        std::pair{"PLY files", Localize(plys, rig, LocalizeConfig{}, {})},
        std::pair{"two threads", Localize(Frames(scene), rig, LocalizeConfig{}, two)}}) {
    ASSERT_EQ(r.clusters.size(), grid.clusters.size()) << name;
    for (size_t k = 0; k < grid.cameras.size(); ++k) {
      EXPECT_EQ(r.cameras[k].palette_rgb, grid.cameras[k].palette_rgb) << name;
      EXPECT_EQ(r.cameras[k].red_points, grid.cameras[k].red_points) << name;
    }
    for (size_t k = 0; k < grid.clusters.size(); ++k) {
      EXPECT_EQ(r.clusters[k].box_min_m, grid.clusters[k].box_min_m) << name;
      EXPECT_EQ(r.clusters[k].box_max_m, grid.clusters[k].box_max_m) << name;
      EXPECT_EQ(r.clusters[k].support, grid.clusters[k].support) << name;
      EXPECT_EQ(r.clusters[k].target.x_mm, grid.clusters[k].target.x_mm) << name;
      EXPECT_EQ(r.clusters[k].target.y_mm, grid.clusters[k].target.y_mm) << name;
    }
  }
  // keep_points: the kept red points are the red points; the workspace crop
  // holds them and more; the palette reference is the palette points' mean,
  // recomputed here in double precision from the camera frame.
  for (size_t k = 0; k < grid.kept.size(); ++k) {
    EXPECT_EQ(grid.kept[k].red.size(), grid.cameras[k].red_points);
    EXPECT_GT(grid.kept[k].workspace.size(), 10 * grid.kept[k].red.size());
    const PointCloud c = FrameToCloud(scene.frames[k]);
    const LocalizeConfig config;
    double sum[3] = {0, 0, 0};
    size_t n = 0;
    for (const ColorPoint& p : c.points) {
      if (!std::isfinite(p.x)) continue;
      const Eigen::Vector3d b =
          rig.cameras[k].base_from_camera.Apply(Eigen::Vector3d(p.x, p.y, p.z));
      if (!config.palette.Contains(b.x(), b.y(), b.z())) continue;
      sum[0] += p.r, sum[1] += p.g, sum[2] += p.b, ++n;
    }
    ASSERT_GT(n, 50u);
    EXPECT_NEAR(static_cast<double>(n), static_cast<double>(grid.cameras[k].palette_points), 2.0);
    for (int ch = 0; ch < 3; ++ch)
      EXPECT_NEAR(sum[ch] / static_cast<double>(n),
                  grid.cameras[k].palette_rgb[static_cast<size_t>(ch)], 0.5);
  }
}

TEST(Localize, ARenderedSceneWithoutItsPaletteIsAnErrorAndAGreenPaletteAWarning) {
  synth::RgbdSceneOptions o;
  o.fruit = synth::RandomFruitRow(8, 3, 1);
  o.width = 320, o.height = 180;
  o.palette = false;
  const synth::RenderedScene none = synth::RenderRgbdScene(o, synth::DefaultRig());
  EXPECT_NE(InputErrorMessage([&] {
              Localize(Frames(none), synth::DefaultRig(), LocalizeConfig{}, {});
            }).find("cam1: 0 points in the palette window"),
            std::string::npos);
  o.palette = true;
  o.palette_rgb = Eigen::Vector3d(0.15, 0.5, 0.1);  // a leaf-green card
  const synth::RenderedScene green = synth::RenderRgbdScene(o, synth::DefaultRig());
  const LocalizeResult r = Localize(Frames(green), synth::DefaultRig(), LocalizeConfig{}, {});
  ASSERT_GE(r.warnings.size(), 2u);
  EXPECT_NE(r.warnings[0].find("is not red"), std::string::npos) << r.warnings[0];
  const SceneScore s = ScoreScene(green.truth, r);
  EXPECT_EQ(s.true_positives, 0u);  // the ripe fruit are not near that colour
}

// ---------------------------------------------------------------- config, outputs

TEST(Localize, TheShippedConfigIsTheDefaultsAndConfigFilesRoundTrip) {
  const LocalizeConfig shipped = ReadLocalizeConfig(SourcePath("data/localize/config.yaml"));
  EXPECT_EQ(ConfigYaml(shipped), ConfigYaml(LocalizeConfig{}));
  EXPECT_EQ(ConfigKeys().size(), 15u);
  const auto dir = ScratchDir("localize_config");
  LocalizeConfig c;
  c.palette.z = {0.31, 0.36};
  c.g_threshold = 28.5;
  c.cluster_min_points = 7;
  c.centre = CentreEstimate::kBox;
  c.order = HarvestOrder::kGantryX;
  const std::string path = WriteText(dir / "c.yaml", ConfigYaml(c));
  EXPECT_EQ(ConfigYaml(ReadLocalizeConfig(path)), ConfigYaml(c));
  const std::string unknown = WriteText(dir / "u.yaml", "r_threshold: 40\ntolerance: 0.01\n");
  EXPECT_EQ(InputErrorMessage([&] {
              ReadLocalizeConfig(unknown);
            }).rfind(unknown + ":2 (tolerance): unknown key 'tolerance'", 0),
            0u);
  const std::string range = WriteText(dir / "r.yaml", "palette_y_m: [0.11, 0.10]\n");
  EXPECT_EQ(InputErrorMessage([&] { ReadLocalizeConfig(range); }),
            range + ":1 (palette_y_m): expected [lo, hi] with lo < hi for 'palette_y_m'");
  const std::string order = WriteText(dir / "o.yaml", "harvest_order: nearest\n");
  EXPECT_EQ(
      InputErrorMessage([&] { ReadLocalizeConfig(order); }),
      order +
          ":1 (harvest_order): expected 'base_y' or 'gantry_x' for 'harvest_order', got 'nearest'");
  const std::string thresholds = WriteText(dir / "t.yaml", "b_threshold: 0\n");
  EXPECT_EQ(InputErrorMessage([&] { ReadLocalizeConfig(thresholds); }),
            thresholds + ": b_threshold: expected a colour difference in (0, 256] levels");
}

TEST(Localize, TargetsCsvRoundTripsEveryFloatAndRefusesBadFiles) {
  const auto dir = ScratchDir("localize_targets_csv");
  std::vector<controller::Target> targets;
  Random rng(9);
  for (int i = 0; i < 32; ++i) {
    const float zb = static_cast<float>(rng.Uniform(50, 250));
    targets.push_back({static_cast<float>(rng.Uniform(0, 480)),
                       static_cast<float>(rng.Uniform(25, 300)), zb,
                       zb + static_cast<float>(rng.Uniform(20, 45))});
  }
  const std::string path = (dir / "targets.csv").string();
  WriteTargetsCsv(path, targets);
  const std::string text = stemcut::testing::ReadText(path);
  EXPECT_EQ(text.substr(0, text.find('\n')), "x_mm,y_mm,z_bottom_mm,z_top_mm");
  const auto back = ReadTargetsCsv(path);
  ASSERT_EQ(back.size(), targets.size());
  for (size_t i = 0; i < targets.size(); ++i) {
    EXPECT_EQ(back[i].x_mm, targets[i].x_mm);
    EXPECT_EQ(back[i].y_mm, targets[i].y_mm);
    EXPECT_EQ(back[i].z_bottom_mm, targets[i].z_bottom_mm);
    EXPECT_EQ(back[i].z_top_mm, targets[i].z_top_mm);
  }
  // Shortest: 150.1f prints as 150.1, not as its double expansion.
  EXPECT_EQ(TargetsCsv({{150.1f, 25.0f, 0.5f, 1e-3f}}),
            "x_mm,y_mm,z_bottom_mm,z_top_mm\n150.1,25,0.5,0.001\n");
  targets.push_back(targets[0]);
  EXPECT_THROW(TargetsCsv(targets), std::invalid_argument);
  EXPECT_TRUE(
      ReadTargetsCsv(WriteText(dir / "empty.csv", "x_mm,y_mm,z_bottom_mm,z_top_mm\n")).empty());
  const params::ParamSet params = params::Defaults();
  const struct {
    std::string text, expected;
  } cases[] = {
      {"x_mm,y_mm,z_top_mm,z_bottom_mm\n1,2,3,4\n",
       ":1: expected the header 'x_mm,y_mm,z_bottom_mm,z_top_mm', got "
       "'x_mm,y_mm,z_top_mm,z_bottom_mm'"},
      {"x_mm,y_mm,z_bottom_mm,z_top_mm\n100,150,180,210\n100,15O,180,210\n",
       ":3:2 (y_mm): expected a finite number of mm, got '15O'"},
      {"x_mm,y_mm,z_bottom_mm,z_top_mm\n100,150,nan,210\n",
       ":2:3 (z_bottom_mm): expected a finite number of mm, got 'nan'"},
      {"x_mm,y_mm,z_bottom_mm,z_top_mm\n100,150,220,210\n",
       ":2:4 (z_top_mm): expected z_top_mm at or above z_bottom_mm"},
      {"x_mm,y_mm,z_bottom_mm,z_top_mm\n100,150,20,210\n",
       ":2: target (100, 150, 20..210) mm leaves the gantry's travel (x 0–480, y 25–300, z 0–300 "
       "mm with the approach 30 mm below and 20 mm above)"},
  };
  int k = 0;
  for (const auto& c : cases) {
    const std::string p = WriteText(dir / ("bad" + std::to_string(k++) + ".csv"), c.text);
    EXPECT_EQ(InputErrorMessage([&] { ReadTargetsCsv(p, &params); }), p + c.expected);
  }
  std::string many = "x_mm,y_mm,z_bottom_mm,z_top_mm\n";
  for (int i = 0; i < 33; ++i) many += "100,150,180,210\n";
  const std::string p = WriteText(dir / "many.csv", many);
  EXPECT_EQ(InputErrorMessage([&] { ReadTargetsCsv(p); }),
            p + ":34: 33 targets: the controller takes at most 32");
}

// A scene truth file is read as strictly as every JSON input: a syntax
// error names its line, a key given twice is refused, a wrong structure says
// what was expected; each an InputError naming the file.
TEST(Localize, BadSceneTruthFilesAreRefusedNamingTheFile) {
  const fs::path dir = ScratchDir("localize_truth_bad");
  const std::string syntax = WriteText(dir / "syntax.json", "{\n  \"schema\": \n}\n");
  EXPECT_THAT(InputErrorMessage([&] { ReadTruth(syntax); }), ::testing::StartsWith(syntax + ":3:"));
  const std::string twice = WriteText(
      dir / "twice.json", "{\"schema\": \"stemcut.scene_truth/1\", \"seed\": 1, \"seed\": 2}\n");
  EXPECT_THAT(InputErrorMessage([&] { ReadTruth(twice); }), ::testing::HasSubstr("seed"));
  const std::string shape =
      WriteText(dir / "shape.json", "{\"schema\": \"stemcut.scene_truth/1\", \"lighting\": 3}\n");
  EXPECT_THAT(InputErrorMessage([&] { ReadTruth(shape); }),
              ::testing::StartsWith(shape + ": expected a scene truth file"));
}

TEST(Localize, JsonAndTableCarryTheTargetsAndWaypoints) {
  std::vector<ColorPoint> pts;
  Palette(&pts);
  Block(&pts, -0.2, -0.01, 0.6, 10, 8, 3, 200, 40, 40);
  const LocalizeResult r = Localize({Cloud(pts)}, IdentityRig(), LocalizeConfig{}, {});
  const nlohmann::json j = nlohmann::json::parse(LocalizeJson(r));
  EXPECT_EQ(j["schema"], "stemcut.localize/1");
  EXPECT_EQ(j["config"]["centre"], "equator");
  EXPECT_EQ(j["config"]["workspace_z_m"], nlohmann::json::array({0.5, 0.7}));
  ASSERT_EQ(j["clusters"].size(), 1u);
  const auto& c = j["clusters"][0];
  EXPECT_EQ(c["support"]["cam1"], 240);
  const controller::Target& t = r.targets[0];
  // Below: 30 mm under the fruit; above: 20 mm over it; retracted 25 mm back along y.
  EXPECT_EQ(c["waypoints_mm"]["below"][2].get<float>(), t.z_bottom_mm - 30.0f);
  EXPECT_EQ(c["waypoints_mm"]["above"][2].get<float>(), t.z_top_mm + 20.0f);
  EXPECT_EQ(c["waypoints_mm"]["retracted"][1].get<float>(), t.y_mm - 25.0f);
  EXPECT_EQ(j["targets"][0]["x_mm"].get<float>(), t.x_mm);
  const OutputTable table = ClusterTable(r);
  EXPECT_EQ(table.columns[1], "x_mm");
  EXPECT_EQ(table.rows.size(), 1u);
}

// ---------------------------------------------------------------- the chain

TEST(Localize, TheShippedSceneFromRenderedCloudsToElevenHarvestedFruit) {
  // The 11 fruit of data/sim/scene.yaml, rendered at the D415's 1280 × 720.
  const sim::Scene shipped = sim::LoadScene(SourcePath("data/sim/scene.yaml"));
  std::vector<controller::Target> truth;
  for (const auto& f : shipped.fruit) truth.push_back(f.target);
  synth::RgbdSceneOptions o;
  o.fruit = synth::FruitAtTargets(truth, synth::DefaultRig());
  const synth::RenderedScene scene = synth::RenderRgbdScene(o, synth::DefaultRig());
  LocalizeOptions lo;
  lo.params = paramio::ReadParamFile(shipped.params_path);
  const LocalizeResult r = Localize(Frames(scene), synth::DefaultRig(), LocalizeConfig{}, lo);
  ASSERT_EQ(r.targets.size(), 11u);
  // Every shipped fruit has its target: x, y within 3 mm; the box's bottom
  // within 3 mm and its top within 6 mm (the calyx hides the top of the fruit).
  for (const auto& want : truth) {
    size_t best = 0;
    for (size_t k = 1; k < r.targets.size(); ++k) {
      if (std::hypot(r.targets[k].x_mm - want.x_mm, r.targets[k].y_mm - want.y_mm) <
          std::hypot(r.targets[best].x_mm - want.x_mm, r.targets[best].y_mm - want.y_mm)) {
        best = k;
      }
    }
    const controller::Target& got = r.targets[best];
    EXPECT_NEAR(got.x_mm, want.x_mm, 3.0);
    EXPECT_NEAR(got.y_mm, want.y_mm, 3.0);
    EXPECT_NEAR(got.z_bottom_mm, want.z_bottom_mm, 3.0);
    EXPECT_NEAR(got.z_top_mm, want.z_top_mm, 6.0);
  }
  // The targets file and the sim scene, as `stemcut localize` writes them.
  const auto dir = ScratchDir("localize_chain");
  const std::string csv = (dir / "targets.csv").string();
  WriteTargetsCsv(csv, r.targets);
  EXPECT_EQ(ReadTargetsCsv(csv, &lo.params).size(), 11u);
  SimSceneOptions so;
  so.template_scene = SourcePath("data/sim/scene.yaml");
  const std::string scene_path = (dir / "sub" / "scene.yaml").string();
  WriteFileAtomic(scene_path, SimSceneYaml(r.targets, scene_path, so));
  const sim::Scene emitted = sim::LoadScene(scene_path);
  ASSERT_EQ(emitted.fruit.size(), 11u);
  EXPECT_EQ(fs::weakly_canonical(emitted.params_path), fs::weakly_canonical(shipped.params_path));
  EXPECT_EQ(emitted.fruit[3].stem_diameter_mm, 2.24);
  // The cut-time curve written in the template travels as written.
  EXPECT_EQ(emitted.cut_time.model, shipped.cut_time.model);
  EXPECT_EQ(emitted.cut_time.curve_params, shipped.cut_time.curve_params);
  EXPECT_EQ(emitted.fruit[3].target.x_mm, r.targets[3].x_mm);
  sim::SimOptions run;
  run.params = lo.params;
  run.params_label = emitted.params_path;
  const sim::SimResult h = sim::Simulate(emitted, run);
  EXPECT_TRUE(h.invariants_held) << h.violation;
  EXPECT_EQ(h.harvest.harvested, 11u);
  EXPECT_FALSE(h.harvest.laser_on_at_end);
}

}  // namespace
}  // namespace stemcut::localize
