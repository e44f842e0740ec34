// Fruit localization (the paper's Algorithms 1 and 2, section IV-A):
//
//   1. each camera's points to the base frame (the rig's base_from_camera);
//   2. EXTR: keep the points inside the workspace window;
//   3. EXTR: the points inside the palette window (the printed calibration
//      palette on the tool's lever); their mean colour is the reference;
//   4. keep the workspace points whose R, G and B each differ from the
//      reference by less than r_th, g_th, b_th: the red points, per camera;
//   5. merge the cameras' red points;
//   6. Euclidean clusters (tolerance t, sizes s_min..s_max), in ascending
//      base-frame y;
//   7. per cluster its bounding box; its targets in the gantry frame.
//
// Windows are open intervals, as Algorithm 2's strict comparisons. The
// colour test is done first (it is the cheaper of the two, and the result is
// the conjunction of both, so the order does not change it); on an RGB-D
// frame the passes run on the pixel grid: only the pixels whose rays can
// meet a window (the window's corners projected into the image) are looked
// at, and only pixels that pass the colour test are deprojected. Clouds and
// frames give bit-identical results (cloud.h's Deprojection).
//
// The centre of a fruit, the controller's x and y: `box` is the bounding
// box's centre (the paper's "geometric center"). The cameras see only the
// front of a fruit, so that centre lies several millimetres towards them.
// `equator` (the default) takes the box's centre across the row (x) and in
// height (y), and in depth (base z: the cameras' viewing direction, as the
// paper's windows imply) fits a fruit that is round in horizontal section,
// as wide as the box, to the points of its middle band that face the
// cameras (see EquatorDepth in localize.cc): the median over those points,
// not the nearest one, so depth noise does not pull it towards the cameras.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "stemcut/controller/controller.h"
#include "stemcut/core/output_table.h"
#include "stemcut/localize/cloud.h"
#include "stemcut/localize/cloud_io.h"
#include "stemcut/localize/rig.h"
#include "stemcut/params/schema.h"

namespace stemcut::localize {

// An axis-aligned window in the base frame, metres; open intervals.
struct Window {
  std::array<double, 2> x = {0.0, 0.0}, y = {0.0, 0.0}, z = {0.0, 0.0};

  bool Contains(double px, double py, double pz) const {
    return px > x[0] && px < x[1] && py > y[0] && py < y[1] && pz > z[0] && pz < z[1];
  }
  std::string ToString() const;  // "x (−0.3, 0.3), y (…), z (…) m"
};

enum class CentreEstimate { kEquator, kBox };
enum class HarvestOrder { kBaseY, kGantryX };

// Every setting of the algorithm; defaults are the paper's where it gives
// them (the windows) and documented choices where it does not. The YAML
// config file has one key per field (ConfigKeys()).
struct LocalizeConfig {
  // EXTR of the workspace, base frame, m (paper: x ±0.3, y ±0.2, z 0.5–0.7).
  Window workspace{{-0.3, 0.3}, {-0.2, 0.2}, {0.5, 0.7}};
  // EXTR of the calibration palette on the lever, base frame, m (paper).
  Window palette{{-0.09, -0.07}, {0.10, 0.11}, {0.30, 0.35}};
  // r_th, g_th, b_th: a red point differs from the palette's mean colour by
  // less than these, in 8-bit levels (not published; chosen on the
  // synthetic suite, seed 1: every preset met the targets for r 40–60,
  // g 25–35, b 25–60; these are the middle. G is the narrow one: lower, dark
  // fruit edges fail; higher, shadowed grey and green pass in low light).
  double r_threshold = 50.0;
  double g_threshold = 30.0;
  double b_threshold = 40.0;
  // t: Euclidean cluster tolerance, m (not published; below the 10 mm
  // between neighbouring fruit, above the D415's point spacing and noise).
  double cluster_tolerance_m = 0.005;
  // s_min, s_max: cluster sizes kept, points of both cameras (not published).
  size_t cluster_min_points = 100;
  size_t cluster_max_points = 200000;
  // Fewer palette points than this in a camera is an error (no reference).
  size_t palette_min_points = 20;
  CentreEstimate centre = CentreEstimate::kEquator;  // the x, y the controller aims at
  HarvestOrder order = HarvestOrder::
      kBaseY;  // base_y: ascending base-frame y (the paper); gantry_x: along the stroke

  bool Validate(std::string* error) const;
};

// The config file's keys with their meaning, in file order.
struct ConfigKey {
  const char* name;
  const char* meaning;
};
std::vector<ConfigKey> ConfigKeys();
// Reads a config file: every key optional, unknown keys refused.
LocalizeConfig ReadLocalizeConfig(const std::string& path);
// The config as a config file (every key), to record what a run used.
std::string ConfigYaml(const LocalizeConfig& config);
const char* ToString(CentreEstimate centre);
const char* ToString(HarvestOrder order);

struct LocalizeOptions {
  int jobs = 1;              // threads: cameras in parallel, clustering in slabs
  bool keep_points = false;  // keep each camera's points for figures
  params::ParamSet params =
      params::Defaults();  // approach offsets; targets must be in travel under it

  bool Validate(std::string* error) const;
};

struct CameraSummary {
  std::string name;             // the rig's name for it
  std::string source;           // its file
  bool organised_pass = false;  // an RGB-D frame, taken on its pixel grid
  size_t points = 0;            // points (or pixels) in the input
  size_t valid =
      0;  // with a measurement (finite coordinates, depth ≠ 0); frames: of the pixels looked at
  size_t nan_points = 0;      // clouds: points with NaN or infinite coordinates
  size_t palette_points = 0;  // in the palette window
  std::array<double, 3> palette_rgb = {0.0, 0.0, 0.0};  // the reference: their mean R, G, B
  size_t red_points = 0;        // in the workspace window and within the thresholds
  size_t workspace_points = 0;  // in the workspace window (counted only with keep_points)
};

// The harvest poses of a target (controller.h's cycle), gantry mm.
struct Waypoints {
  std::array<float, 3> below{}, above{}, retracted{};
};
Waypoints HarvestWaypoints(const controller::Target& target, const params::ParamSet& params);

struct FruitCluster {
  Eigen::Vector3d box_min_m = Eigen::Vector3d::Zero();  // bounding box, base frame
  Eigen::Vector3d box_max_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_m = Eigen::Vector3d::Zero();     // centroid of its points
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();   // the fruit centre (config.centre)
  Eigen::Vector3d centre_mm = Eigen::Vector3d::Zero();  // the same in the gantry frame
  size_t points = 0;
  std::vector<size_t> support;  // points from each camera
  controller::Target target;    // x, y of the centre; z from the points' gantry-z extent
  bool in_travel = false;       // controller::TargetInTravel under the options' parameters
  int target_row = -1;          // its row in `targets`, or -1
};

// Per camera, its points in the base frame (keep_points): the workspace
// window, the palette window, and the red ones.
struct KeptPoints {
  std::vector<ColorPoint> workspace, palette, red;
};

struct LocalizeResult {
  LocalizeConfig config;
  params::ParamSet params{};
  std::vector<CameraSummary> cameras;
  size_t red_points = 0;                        // merged
  std::vector<FruitCluster> clusters;           // harvest order
  size_t dropped_small = 0, dropped_large = 0;  // components outside s_min..s_max
  size_t grid_cells = 0;
  std::vector<controller::Target>
      targets;  // for the controller: in travel, at most kMaxTargets, harvest order
  std::vector<std::string> warnings;
  std::vector<KeptPoints> kept;  // keep_points only
};

// One camera's data with the rig's camera of the same position. Throws
// InputError for an empty cloud, no valid point, too few palette points, or
// a camera count that is not the rig's.
LocalizeResult Localize(const std::vector<CameraData>& cameras, const Rig& rig,
                        const LocalizeConfig& config, const LocalizeOptions& options);

// Outputs: the clusters (one row each), and the whole result as JSON
// (schema stemcut.localize/1).
OutputTable ClusterTable(const LocalizeResult& result);
std::string LocalizeJson(const LocalizeResult& result);

}  // namespace stemcut::localize
