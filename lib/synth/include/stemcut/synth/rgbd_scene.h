// Synthetic two-camera RGB-D scenes of table-top strawberries with a known
// truth, rendered as a pair of RealSense D415 frames (aligned colour and
// 16-bit depth on the colour camera's grid) for `stemcut localize`.
//
// The scene, in the harvester's base frame (x along the row, y down, z away
// from the cameras; DefaultRig() places the paper's workspace window over
// the row of data/sim/scene.yaml):
//   fruit     ellipsoids hanging with their long axis vertical: ripe ones
//             red, unripe ones white or green; a surface texture of achenes
//             (yellow seeds) and a gentle albedo variation; a glossy
//             highlight; a green calyx on top and a stem up to the table;
//   leaves    green elliptical discs behind and above the fruit;
//   table     the gutter's front face and underside above the fruit, a back
//             wall and a floor far behind and below;
//   palette   the printed red calibration card on the tool's lever, facing
//             the cameras, filling the paper's palette window; the lever.
// Lighting (kLightingPresets): an illuminant colour, a brightness after the
// camera's auto-exposure, a share of ambient light against a key light from
// above and in front, and sensor noise; both the fruit and the palette shift
// with it. Each camera also has its own colour gains (no shared white balance).
// Colour: albedo × light, sRGB gamma, noise, 8 bits.
// Depth: the D415's stereo model, σ_z = z² · subpixel / (f · baseline), then
// quantised to depth_scale_m; no depth below min_depth_m, beyond
// max_depth_m, and on a random share of pixels.
// Not modelled: flying pixels at depth edges, infrared speckle texture,
// correlated stereo noise, motion, lens distortion.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "stemcut/controller/controller.h"
#include "stemcut/localize/accuracy.h"
#include "stemcut/localize/cloud.h"
#include "stemcut/localize/rig.h"

namespace stemcut::synth {

enum class Lighting { kLowIndoor, kMediumIndoor, kIndirectSun };

struct LightingPreset {
  Lighting lighting;
  const char* name;
  const char* meaning;
  double illuminant[3];  // relative R, G, B of the light, as the camera sees it
  double
      brightness;  // scene brightness after auto-exposure (1: a white card facing the light reads full scale)
  double ambient;       // share of direction-free light; the rest comes from the key light
  double noise_levels;  // colour noise, standard deviation in 8-bit levels
};

// The lighting presets, one table (the paper's three conditions).
inline constexpr LightingPreset kLightingPresets[] = {
    {Lighting::kLowIndoor,
     "low_indoor",
     "dim warm lamp light at night: warm cast, auto-exposure at its gain limit, dark and noisy",
     {1.0, 0.80, 0.56},
     0.55,
     0.35,
     4.0},
    {Lighting::kMediumIndoor,
     "medium_indoor",
     "office LED lighting: near-neutral, well exposed",
     {1.0, 0.96, 0.88},
     0.80,
     0.40,
     2.0},
    {Lighting::kIndirectSun,
     "indirect_sun",
     "daylight through a window, no direct sun: cool cast, bright, mostly diffuse",
     {0.86, 0.97, 1.12},
     1.0,
     0.60,
     1.5},
};

const LightingPreset& Preset(Lighting lighting);
// nullptr for an unknown name.
const LightingPreset* FindLighting(std::string_view name);
// "low_indoor, medium_indoor, indirect_sun", for messages.
std::string LightingNames();

struct SynthFruit {
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();  // base frame
  double radius_m = 0.014;                             // horizontal semi-axes (base x and z)
  double half_height_m = 0.019;                        // vertical semi-axis (base y)
  bool ripe = true;
};

struct RgbdSceneOptions {
  std::vector<SynthFruit> fruit;  // the fruit to render
  Lighting lighting = Lighting::kMediumIndoor;
  uint64_t seed = 1;  // noise, texture, leaves, camera gains
  int width = 1280;   // pixels of each camera's frame (D415 colour: 1280 × 720)
  int height = 720;
  double fx_px_at_1280 =
      920.0;  // focal length at 1280 px wide (about 69° across); scales with width
  double depth_scale_m = 0.001;  // metres per depth unit (the D415's default)
  double depth_subpixel = 0.08;  // stereo matching noise, pixels (D415: about 0.08)
  double baseline_m = 0.055;     // the D415's stereo baseline
  double min_depth_m = 0.3;      // nearer surfaces have no depth
  double max_depth_m = 3.0;      // farther ones neither
  double dropout = 0.005;        // share of pixels with no depth at random
  int leaves = 8;                // leaves behind and above the row
  bool palette = true;           // the calibration card on the lever
  Eigen::Vector3d palette_rgb{0.70, 0.09, 0.11};  // its albedo (a printed strawberry red)

  bool Validate(std::string* error) const;
};

struct RenderedScene {
  std::vector<localize::RgbdFrame> frames;  // one per rig camera
  localize::SceneTruth truth;
};

// The rig the synthetic scenes use: two D415s 0.4 m apart along the row,
// 0.2 m in front of the base origin, each turned 12° towards the middle;
// gantry_from_base puts the base frame's x along the gantry's x (offset to
// the row's middle), base z (depth) along gantry y and base y (down) against
// gantry z (up).
localize::Rig DefaultRig();

RenderedScene RenderRgbdScene(const RgbdSceneOptions& options, const localize::Rig& rig);

// `ripe` + `unripe` fruit placed at random along the row inside the
// default workspace, every pair at least `min_gap_m` apart (between bounding
// spheres, so the ellipsoids are at least that far apart too).
std::vector<SynthFruit> RandomFruitRow(uint64_t seed, int ripe, int unripe,
                                       double min_gap_m = 0.010);

// Fruit where a sim scene's targets are (gantry mm): centred on (x, y) and
// the middle of z_bottom..z_top, as tall as that, and width_ratio as wide.
std::vector<SynthFruit> FruitAtTargets(const std::vector<controller::Target>& targets,
                                       const localize::Rig& rig, double width_ratio = 0.75);

// The standard accuracy suite: `scenes` seeded random rows cycling the three
// lighting presets (4–8 ripe and 1–3 unripe fruit each).
struct SceneSuiteEntry {
  std::string name;  // a directory name: scene_007_indirect_sun
  RgbdSceneOptions options;
};
std::vector<SceneSuiteEntry> StandardSceneSuite(int scenes, uint64_t seed, int width, int height);

}  // namespace stemcut::synth
