#include "stemcut/localize/localize.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <exception>
#include <nlohmann/json.hpp>
#include <thread>

#include "stemcut/core/error.h"
#include "stemcut/core/yaml_input.h"
#include "stemcut/localize/cluster.h"

namespace stemcut::localize {

std::string Window::ToString() const {
  return fmt::format("x ({:g}, {:g}), y ({:g}, {:g}), z ({:g}, {:g}) m", x[0], x[1], y[0], y[1],
                     z[0], z[1]);
}

const char* ToString(CentreEstimate centre) {
  return centre == CentreEstimate::kBox ? "box" : "equator";
}

const char* ToString(HarvestOrder order) {
  return order == HarvestOrder::kGantryX ? "gantry_x" : "base_y";
}

// ------------------------------------------------------------ configuration

bool LocalizeConfig::Validate(std::string* error) const {
  for (const auto& [name, w] :
       {std::pair{"workspace", &workspace}, std::pair{"palette", &palette}}) {
    for (const auto& [axis, r] :
         {std::pair{"x", &w->x}, std::pair{"y", &w->y}, std::pair{"z", &w->z}}) {
      if (!std::isfinite((*r)[0]) || !std::isfinite((*r)[1]) || !((*r)[0] < (*r)[1])) {
        *error = fmt::format("{}_{}_m: expected finite limits [lo, hi] with lo < hi", name, axis);
        return false;
      }
    }
  }
  for (const auto& [name, v] :
       {std::pair{"r_threshold", r_threshold}, std::pair{"g_threshold", g_threshold},
        std::pair{"b_threshold", b_threshold}}) {
    if (!(v > 0.0 && v <= 256.0)) {
      *error = fmt::format("{}: expected a colour difference in (0, 256] levels", name);
      return false;
    }
  }
  if (!(cluster_tolerance_m > 0.0 && cluster_tolerance_m <= 0.1)) {
    *error = "cluster_tolerance_m: expected a tolerance in (0, 0.1] m";
    return false;
  }
  if (cluster_min_points < 1 || cluster_min_points > cluster_max_points) {
    *error = "cluster_min_points: expected 1 ≤ cluster_min_points ≤ cluster_max_points";
    return false;
  }
  if (palette_min_points < 1) {
    *error = "palette_min_points: expected at least 1";
    return false;
  }
  return true;
}

namespace {

using Range = std::array<double, 2>;

Range ReadRange(const std::string& path, const YAML::Node& node, const char* key) {
  const auto v = YamlAs<std::vector<double>>(path, node, key, "a list [lo, hi] of metres");
  if (v.size() != 2 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || !(v[0] < v[1])) {
    throw InputError(YamlWhere(path, node, key),
                     std::string("expected [lo, hi] with lo < hi for '") + key + "'");
  }
  return {v[0], v[1]};
}

double ReadNumber(const std::string& path, const YAML::Node& node, const char* key) {
  const double v = YamlAs<double>(path, node, key, "a number");
  if (!std::isfinite(v))
    throw InputError(YamlWhere(path, node, key), std::string("expected a finite '") + key + "'");
  return v;
}

size_t ReadCount(const std::string& path, const YAML::Node& node, const char* key) {
  return YamlAs<size_t>(path, node, key, "a count (integer ≥ 0)");
}

std::string RangeText(const Range& r) {
  return fmt::format("[{}, {}]", r[0], r[1]);
}

struct KeyEntry {
  const char* name;
  const char* meaning;
  void (*read)(const std::string& path, const YAML::Node& node, const char* key, LocalizeConfig* c);
  std::string (*write)(const LocalizeConfig& c);
};

// The config file's keys: one table for reading, writing and documenting them.
const KeyEntry kKeys[] = {
    {"workspace_x_m", "EXTR window of the workspace, x limits, base frame, m (paper: -0.3, 0.3)",
     [](const std::string& p, const YAML::Node& n, const char* k, LocalizeConfig* c) {
       c->workspace.x = ReadRange(p, n, k);
     },
     [](const LocalizeConfig& c) { return RangeText(c.workspace.x); }},
    {"workspace_y_m", "EXTR window of the workspace, y limits, m (paper: -0.2, 0.2)",
     [](const std::string& p, const YAML::Node& n, const char* k, LocalizeConfig* c) {
       c->workspace.y = ReadRange(p, n, k);
     },
     [](const LocalizeConfig& c) { return RangeText(c.workspace.y); }},
    {"workspace_z_m", "EXTR window of the workspace, z limits, m (paper: 0.5, 0.7)",
     [](const std::string& p, const YAML::Node& n, const char* k, LocalizeConfig* c) {
       c->workspace.z = ReadRange(p, n, k);
     },
     [](const LocalizeConfig& c) { return RangeText(c.workspace.z); }},
    {"palette_x_m", "EXTR window of the calibration palette, x limits, m (paper: -0.09, -0.07)",
     [](const std::string& p, const YAML::Node& n, const char* k, LocalizeConfig* c) {
       c->palette.x = ReadRange(p, n, k);
     },
     [](const LocalizeConfig& c) { return RangeText(c.palette.x); }},
    {"palette_y_m", "EXTR window of the calibration palette, y limits, m (paper: 0.10, 0.11)",
     [](const std::string& p, const YAML::Node& n, const char* k, LocalizeConfig* c) {
       c->palette.y = ReadRange(p, n, k);
     },
     [](const LocalizeConfig& c) { return RangeText(c.palette.y); }},
    {"palette_z_m", "EXTR window of the calibration palette, z limits, m (paper: 0.30, 0.35)",
     [](const std::string& p, const YAML::Node& n, const char* k, LocalizeConfig* c) {
       c->palette.z = ReadRange(p, n, k);
     },
     [](const LocalizeConfig& c) { return RangeText(c.palette.z); }},
    {"r_threshold", "r_th: |R - palette mean R| must be below this, 8-bit levels",
     [](const std::string& p, const YAML::Node& n, const char* k, LocalizeConfig* c) {
       c->r_threshold = ReadNumber(p, n, k);
     },
     [](const LocalizeConfig& c) { return fmt::format("{}", c.r_threshold); }},
    {"g_threshold", "g_th: |G - palette mean G| must be below this, 8-bit levels",
     [](const std::string& p, const YAML::Node& n, const char* k, LocalizeConfig* c) {
       c->g_threshold = ReadNumber(p, n, k);
     },
     [](const LocalizeConfig& c) { return fmt::format("{}", c.g_threshold); }},
    {"b_threshold", "b_th: |B - palette mean B| must be below this, 8-bit levels",
     [](const std::string& p, const YAML::Node& n, const char* k, LocalizeConfig* c) {
       c->b_threshold = ReadNumber(p, n, k);
     },
     [](const LocalizeConfig& c) { return fmt::format("{}", c.b_threshold); }},
    {"cluster_tolerance_m", "t: Euclidean cluster tolerance, m (neighbours are closer than t)",
     [](const std::string& p, const YAML::Node& n, const char* k, LocalizeConfig* c) {
       c->cluster_tolerance_m = ReadNumber(p, n, k);
     },
     [](const LocalizeConfig& c) { return fmt::format("{}", c.cluster_tolerance_m); }},
    {"cluster_min_points", "s_min: smallest cluster kept, points (both cameras)",
     [](const std::string& p, const YAML::Node& n, const char* k, LocalizeConfig* c) {
       c->cluster_min_points = ReadCount(p, n, k);
     },
     [](const LocalizeConfig& c) { return fmt::format("{}", c.cluster_min_points); }},
    {"cluster_max_points", "s_max: largest cluster kept, points",
     [](const std::string& p, const YAML::Node& n, const char* k, LocalizeConfig* c) {
       c->cluster_max_points = ReadCount(p, n, k);
     },
     [](const LocalizeConfig& c) { return fmt::format("{}", c.cluster_max_points); }},
    {"palette_min_points", "fewer points than this in a camera's palette window is an error",
     [](const std::string& p, const YAML::Node& n, const char* k, LocalizeConfig* c) {
       c->palette_min_points = ReadCount(p, n, k);
     },
     [](const LocalizeConfig& c) { return fmt::format("{}", c.palette_min_points); }},
    {"centre",
     "the fruit centre the controller aims at: equator (fitted in depth) or box (the paper's box "
     "centre)",
     [](const std::string& p, const YAML::Node& n, const char* k, LocalizeConfig* c) {
       const auto v = YamlAs<std::string>(p, n, k, "equator or box");
       if (v == "box")
         c->centre = CentreEstimate::kBox;
       else if (v == "equator")
         c->centre = CentreEstimate::kEquator;
       else
         throw InputError(YamlWhere(p, n, k),
                          "expected 'equator' or 'box' for 'centre', got '" + v + "'");
     },
     [](const LocalizeConfig& c) { return std::string(ToString(c.centre)); }},
    {"harvest_order",
     "target order: base_y (ascending base-frame y, the paper) or gantry_x (along the stroke)",
     [](const std::string& p, const YAML::Node& n, const char* k, LocalizeConfig* c) {
       const auto v = YamlAs<std::string>(p, n, k, "base_y or gantry_x");
       if (v == "base_y")
         c->order = HarvestOrder::kBaseY;
       else if (v == "gantry_x")
         c->order = HarvestOrder::kGantryX;
       else
         throw InputError(YamlWhere(p, n, k),
                          "expected 'base_y' or 'gantry_x' for 'harvest_order', got '" + v + "'");
     },
     [](const LocalizeConfig& c) { return std::string(ToString(c.order)); }},
};

}  // namespace

std::vector<ConfigKey> ConfigKeys() {
  std::vector<ConfigKey> out;
  for (const KeyEntry& k : kKeys) out.push_back({k.name, k.meaning});
  return out;
}

LocalizeConfig ReadLocalizeConfig(const std::string& path) {
  const YAML::Node root = LoadYamlMap(path);
  std::set<std::string> known;
  for (const KeyEntry& k : kKeys) known.insert(k.name);
  CheckYamlKeys(path, root, "", known);
  LocalizeConfig c;
  for (const KeyEntry& k : kKeys) {
    if (root[k.name]) k.read(path, root[k.name], k.name, &c);
  }
  std::string error;
  if (!c.Validate(&error)) throw InputError(InFile(path), error);
  return c;
}

std::string ConfigYaml(const LocalizeConfig& config) {
  std::string out;
  for (const KeyEntry& k : kKeys)
    out += fmt::format("{}: {}  # {}\n", k.name, k.write(config), k.meaning);
  return out;
}

bool LocalizeOptions::Validate(std::string* error) const {
  if (jobs < 1) {
    *error = "jobs must be at least 1";
    return false;
  }
  const params::Result r = params::Validate(params);
  if (!r.ok()) {
    *error = std::string("the parameter set is invalid: ") + params::ToString(r.status) +
             (r.field != nullptr ? std::string(" (") + r.field->name + ")" : std::string());
    return false;
  }
  return true;
}

Waypoints HarvestWaypoints(const controller::Target& t, const params::ParamSet& params) {
  Waypoints w;
  w.below = {t.x_mm, t.y_mm, t.z_bottom_mm - params.approach_below_mm};
  w.above = {t.x_mm, t.y_mm, t.z_top_mm + params.approach_above_mm};
  w.retracted = {t.x_mm, t.y_mm - controller::config::kRetractMm,
                 t.z_top_mm + params.approach_above_mm};
  return w;
}

// ------------------------------------------------------------ the passes

namespace {

// base_from_camera in single precision: every path transforms through it.
struct AffineF {
  float m[12];

  explicit AffineF(const RigidTransform& t) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) m[4 * r + c] = static_cast<float>(t.rotation(r, c));
      m[4 * r + 3] = static_cast<float>(t.translation(r));
    }
  }
  void Apply(float x, float y, float z, float* out) const {
    out[0] = m[0] * x + m[1] * y + m[2] * z + m[3];
    out[1] = m[4] * x + m[5] * y + m[6] * z + m[7];
    out[2] = m[8] * x + m[9] * y + m[10] * z + m[11];
  }
};

bool Inside(const Window& w, const float* p) {
  return w.Contains(static_cast<double>(p[0]), static_cast<double>(p[1]),
                    static_cast<double>(p[2]));
}

// Per channel, whether a level passes |level − reference| < threshold.
struct ColourTest {
  std::array<uint8_t, 256> r{}, g{}, b{};

  ColourTest(const std::array<double, 3>& reference, const LocalizeConfig& c) {
    for (int v = 0; v < 256; ++v) {
      r[static_cast<size_t>(v)] = std::fabs(v - reference[0]) < c.r_threshold;
      g[static_cast<size_t>(v)] = std::fabs(v - reference[1]) < c.g_threshold;
      b[static_cast<size_t>(v)] = std::fabs(v - reference[2]) < c.b_threshold;
    }
  }
  bool Pass(uint8_t rv, uint8_t gv, uint8_t bv) const { return (r[rv] & g[gv] & b[bv]) != 0; }
};

// The pixels whose rays can meet `window`: the bounding rectangle of its
// corners projected into the image, two pixels wider; the whole image
// when a corner lies behind the camera.
struct PixelRect {
  size_t u0 = 0, u1 = 0, v0 = 0, v1 = 0;  // [u0, u1) × [v0, v1)
};

PixelRect RaysMeeting(const Window& w, const RigidTransform& base_from_camera,
                      const Intrinsics& in) {
  const RigidTransform camera_from_base = base_from_camera.Inverse();
  double u_lo = INFINITY, u_hi = -INFINITY, v_lo = INFINITY, v_hi = -INFINITY;
  PixelRect full{0, static_cast<size_t>(in.width), 0, static_cast<size_t>(in.height)};
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d corner(w.x[k & 1], w.y[(k >> 1) & 1], w.z[(k >> 2) & 1]);
    const Eigen::Vector3d c = camera_from_base.Apply(corner);
    if (!(c.z() > 1e-6)) return full;
    const double u = in.fx * c.x() / c.z() + in.ppx, v = in.fy * c.y() / c.z() + in.ppy;
    u_lo = std::min(u_lo, u), u_hi = std::max(u_hi, u), v_lo = std::min(v_lo, v),
    v_hi = std::max(v_hi, v);
  }
  auto clamp = [](double value, int size) {
    return static_cast<size_t>(std::clamp(value, 0.0, static_cast<double>(size)));
  };
  PixelRect r;
  r.u0 = clamp(std::floor(u_lo) - 2.0, in.width), r.u1 = clamp(std::ceil(u_hi) + 3.0, in.width);
  r.v0 = clamp(std::floor(v_lo) - 2.0, in.height), r.v1 = clamp(std::ceil(v_hi) + 3.0, in.height);
  return r;
}

struct CameraOutcome {
  CameraSummary summary;
  std::vector<Point3> red;
  std::vector<std::array<uint8_t, 3>> red_rgb;  // keep_points only
  KeptPoints kept;
};

ColorPoint BasePoint(const float* b, uint8_t r, uint8_t g, uint8_t bl) {
  ColorPoint p;
  p.x = b[0], p.y = b[1], p.z = b[2], p.r = r, p.g = g, p.b = bl;
  return p;
}

std::array<double, 3> PaletteReference(const CameraSummary& s, const uint64_t sum[3],
                                       const LocalizeConfig& config, const Window& palette) {
  if (s.palette_points < config.palette_min_points) {
    throw InputError(
        InFile(s.source),
        fmt::format("{} point{} in the palette window {} of the base frame, expected at least {}: "
                    "is the lever's calibration palette in view, and is the rig ({}) right?",
                    s.palette_points, s.palette_points == 1 ? "" : "s", palette.ToString(),
                    config.palette_min_points, s.name));
  }
  const double n = static_cast<double>(s.palette_points);
  return {static_cast<double>(sum[0]) / n, static_cast<double>(sum[1]) / n,
          static_cast<double>(sum[2]) / n};
}

// An RGB-D frame on its pixel grid.
void FramePass(const RgbdFrame& frame, const RigidTransform& base_from_camera,
               const LocalizeConfig& config, bool keep, CameraOutcome* out) {
  CameraSummary& s = out->summary;
  s.organised_pass = true;
  s.points = frame.pixels();
  const Deprojection deproject(frame);
  const AffineF T(base_from_camera);
  const size_t width = static_cast<size_t>(frame.intrinsics.width);
  float b[3];
  // The palette window's pixels.
  uint64_t sum[3] = {0, 0, 0};
  const PixelRect pr = RaysMeeting(config.palette, base_from_camera, frame.intrinsics);
  for (size_t v = pr.v0; v < pr.v1; ++v) {
    for (size_t u = pr.u0; u < pr.u1; ++u) {
      const size_t i = v * width + u;
      if (frame.depth[i] == 0) continue;
      const ColorPoint p = deproject.Point(frame, u, v);
      T.Apply(p.x, p.y, p.z, b);
      if (!Inside(config.palette, b)) continue;
      ++s.palette_points;
      sum[0] += p.r, sum[1] += p.g, sum[2] += p.b;
      if (keep) out->kept.palette.push_back(BasePoint(b, p.r, p.g, p.b));
    }
  }
  // Valid pixels, and the red ones, over the workspace window's pixels.
  const PixelRect wr = RaysMeeting(config.workspace, base_from_camera, frame.intrinsics);
  if (wr.u0 >= wr.u1 || wr.v0 >= wr.v1) {
    throw InputError(InFile(s.source), "the workspace window " + config.workspace.ToString() +
                                           " is not in this camera's view: is the rig (" + s.name +
                                           ") right?");
  }
  const uint16_t* depth = frame.depth.data();
  const uint8_t* rgb = frame.rgb.data();
  s.palette_rgb = PaletteReference(s, sum, config, config.palette);
  const ColourTest colour(s.palette_rgb, config);
  size_t valid = 0;
  for (size_t v = wr.v0; v < wr.v1; ++v) {
    for (size_t u = wr.u0; u < wr.u1; ++u) {
      const size_t i = v * width + u;
      if (depth[i] == 0) continue;
      ++valid;
      if (!colour.Pass(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2])) continue;
      const ColorPoint p = deproject.Point(frame, u, v);
      T.Apply(p.x, p.y, p.z, b);
      if (!Inside(config.workspace, b)) continue;
      out->red.push_back({b[0], b[1], b[2]});
      if (keep) out->red_rgb.push_back({p.r, p.g, p.b});
    }
  }
  s.valid = valid;
  if (valid == 0) {
    throw InputError(
        InFile(s.source),
        "no pixel with depth where the workspace window is in view (every depth is 0)");
  }
  if (keep) {
    for (size_t v = wr.v0; v < wr.v1; ++v) {
      for (size_t u = wr.u0; u < wr.u1; ++u) {
        if (depth[v * width + u] == 0) continue;
        const ColorPoint p = deproject.Point(frame, u, v);
        T.Apply(p.x, p.y, p.z, b);
        if (Inside(config.workspace, b)) out->kept.workspace.push_back(BasePoint(b, p.r, p.g, p.b));
      }
    }
    s.workspace_points = out->kept.workspace.size();
  }
}

// A cloud, point by point.
void CloudPass(const PointCloud& cloud, const RigidTransform& base_from_camera,
               const LocalizeConfig& config, bool keep, CameraOutcome* out) {
  CameraSummary& s = out->summary;
  s.points = cloud.points.size();
  if (cloud.points.empty()) throw InputError(InFile(s.source), "the cloud has no points");
  const AffineF T(base_from_camera);
  // The palette window's bounding sphere, in the camera frame (the transform
  // is rigid, so distances agree); a millimetre wider than float rounding needs.
  const Eigen::Vector3d centre_base((config.palette.x[0] + config.palette.x[1]) / 2,
                                    (config.palette.y[0] + config.palette.y[1]) / 2,
                                    (config.palette.z[0] + config.palette.z[1]) / 2);
  const double radius = 0.5 * std::hypot(config.palette.x[1] - config.palette.x[0],
                                         config.palette.y[1] - config.palette.y[0],
                                         config.palette.z[1] - config.palette.z[0]) +
                        1e-3;
  const Eigen::Vector3f centre = base_from_camera.Inverse().Apply(centre_base).cast<float>();
  const float radius2 = static_cast<float>(radius * radius);
  uint64_t sum[3] = {0, 0, 0};
  float b[3];
  for (const ColorPoint& p : cloud.points) {
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) {
      ++s.nan_points;
      continue;
    }
    ++s.valid;
    const float dx = p.x - centre.x(), dy = p.y - centre.y(), dz = p.z - centre.z();
    if (dx * dx + dy * dy + dz * dz > radius2) continue;
    T.Apply(p.x, p.y, p.z, b);
    if (!Inside(config.palette, b)) continue;
    ++s.palette_points;
    sum[0] += p.r, sum[1] += p.g, sum[2] += p.b;
    if (keep) out->kept.palette.push_back(BasePoint(b, p.r, p.g, p.b));
  }
  if (s.valid == 0)
    throw InputError(InFile(s.source),
                     "the cloud has no valid point (every point is NaN or infinite)");
  s.palette_rgb = PaletteReference(s, sum, config, config.palette);
  const ColourTest colour(s.palette_rgb, config);
  for (const ColorPoint& p : cloud.points) {
    if (!colour.Pass(p.r, p.g, p.b) ||
        !(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)))
      continue;
    T.Apply(p.x, p.y, p.z, b);
    if (!Inside(config.workspace, b)) continue;
    out->red.push_back({b[0], b[1], b[2]});
    if (keep) out->red_rgb.push_back({p.r, p.g, p.b});
  }
  if (keep) {
    for (const ColorPoint& p : cloud.points) {
      if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) continue;
      T.Apply(p.x, p.y, p.z, b);
      if (Inside(config.workspace, b)) out->kept.workspace.push_back(BasePoint(b, p.r, p.g, p.b));
    }
    s.workspace_points = out->kept.workspace.size();
  }
}

// The depth (base z) of the centre of a fruit round in horizontal section:
// each point of the middle band (|y − y_c| ≤ 0.15 of the half height, so the
// section there is within 1.2% of the widest, and |x − x_c| ≤ half the
// radius, facing the cameras) gives z + √(R² − (x − x_c)²) with R the box's
// half width; the median of those. Fewer than 10 such points: z_min + R.
double EquatorDepth(const std::vector<Point3>& red, const std::vector<uint32_t>& indices,
                    const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const Eigen::Vector3d c = (lo + hi) / 2.0;
  const double radius = (hi.x() - lo.x()) / 2.0, half_height = (hi.y() - lo.y()) / 2.0;
  std::vector<double> depths;
  for (uint32_t i : indices) {
    const double dx = static_cast<double>(red[i].x) - c.x(),
                 dy = static_cast<double>(red[i].y) - c.y();
    if (std::fabs(dy) > 0.15 * half_height || std::fabs(dx) > 0.5 * radius) continue;
    depths.push_back(static_cast<double>(red[i].z) + std::sqrt(radius * radius - dx * dx));
  }
  if (depths.size() < 10) return lo.z() + radius;
  const size_t mid = depths.size() / 2;
  std::nth_element(depths.begin(), depths.begin() + static_cast<std::ptrdiff_t>(mid), depths.end());
  return depths[mid];
}

bool LooksRed(const std::array<double, 3>& rgb) {
  const double other = std::max(rgb[1], rgb[2]);
  return rgb[0] >= 1.5 * other && rgb[0] - other >= 20.0;
}

}  // namespace

LocalizeResult Localize(const std::vector<CameraData>& cameras, const Rig& rig,
                        const LocalizeConfig& config, const LocalizeOptions& options) {
  std::string error;
  if (!config.Validate(&error)) throw InputError(error);
  if (!options.Validate(&error)) throw InputError(error);
  if (cameras.size() != rig.cameras.size()) {
    throw InputError(InFile(rig.source),
                     fmt::format("the rig has {} camera{}, but {} were given", rig.cameras.size(),
                                 rig.cameras.size() == 1 ? "" : "s", cameras.size()));
  }
  LocalizeResult result;
  result.config = config;
  result.params = options.params;
  const size_t n_cam = cameras.size();
  std::vector<CameraOutcome> outcomes(n_cam);
  std::vector<std::exception_ptr> failures(n_cam);
  auto run = [&](size_t k) {
    try {
      CameraOutcome& o = outcomes[k];
      o.summary.name = rig.cameras[k].name;
      o.summary.source = cameras[k].source();
      const RigidTransform& T = rig.cameras[k].base_from_camera;
      if (const auto* frame = std::get_if<RgbdFrame>(&cameras[k].data)) {
        FramePass(*frame, T, config, options.keep_points, &o);
      } else {
        CloudPass(std::get<PointCloud>(cameras[k].data), T, config, options.keep_points, &o);
      }
    } catch (...) {
      failures[k] = std::current_exception();
    }
  };
  if (options.jobs > 1 && n_cam > 1) {
    std::vector<std::thread> threads;
    for (size_t k = 1; k < n_cam; ++k) threads.emplace_back(run, k);
    run(0);
    for (auto& t : threads) t.join();
  } else {
    for (size_t k = 0; k < n_cam; ++k) run(k);
  }
  for (const auto& f : failures) {
    if (f) std::rethrow_exception(f);
  }

  // Merge, camera by camera.
  std::vector<Point3> red;
  std::vector<size_t> first_of_camera;
  for (size_t k = 0; k < n_cam; ++k) {
    CameraOutcome& o = outcomes[k];
    CameraSummary& s = o.summary;
    s.red_points = o.red.size();
    first_of_camera.push_back(red.size());
    red.insert(red.end(), o.red.begin(), o.red.end());
    const auto* cloud = std::get_if<PointCloud>(&cameras[k].data);
    if (s.nan_points > 0 && cloud != nullptr && !cloud->organised()) {
      result.warnings.push_back(
          fmt::format("{} ({}): skipped {} points with NaN or infinite coordinates", s.name,
                      s.source, s.nan_points));
    }
    if (!LooksRed(s.palette_rgb)) {
      result.warnings.push_back(fmt::format(
          "{} ({}): the palette's mean colour (R, G, B) = ({:.0f}, {:.0f}, {:.0f}) is not red: is "
          "the calibration palette in place? Points near that colour are taken as fruit",
          s.name, s.source, s.palette_rgb[0], s.palette_rgb[1], s.palette_rgb[2]));
    }
    if (o.red.empty()) {
      result.warnings.push_back(
          fmt::format("{} ({}): no point in the workspace window {} within the colour thresholds",
                      s.name, s.source, config.workspace.ToString()));
    }
    if (options.keep_points) {
      for (size_t i = 0; i < o.red.size(); ++i) {
        ColorPoint p;
        p.x = o.red[i].x, p.y = o.red[i].y, p.z = o.red[i].z;
        p.r = o.red_rgb[i][0], p.g = o.red_rgb[i][1], p.b = o.red_rgb[i][2];
        o.kept.red.push_back(p);
      }
      result.kept.push_back(std::move(o.kept));
    }
    result.cameras.push_back(std::move(s));
  }
  first_of_camera.push_back(red.size());
  result.red_points = red.size();

  ClusterOptions co;
  co.tolerance_m = config.cluster_tolerance_m;
  co.min_points = config.cluster_min_points;
  co.max_points = config.cluster_max_points;
  co.jobs = options.jobs;
  const Clustering clustering = EuclideanClusters(red, co);
  result.dropped_small = clustering.too_small;
  result.dropped_large = clustering.too_large;
  result.grid_cells = clustering.cells;

  const Eigen::RowVector3d gantry_z_row = Rig::kMmPerM * rig.gantry_from_base.rotation.row(2);
  const double gantry_z0 = rig.gantry_from_base.translation.z();
  for (const auto& indices : clustering.clusters) {
    FruitCluster f;
    f.points = indices.size();
    f.support.assign(n_cam, 0);
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY),
                    hi = Eigen::Vector3d::Constant(-INFINITY);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double z_lo = INFINITY, z_hi = -INFINITY;
    size_t cam = 0;
    for (uint32_t i : indices) {
      while (i >= first_of_camera[cam + 1]) ++cam;
      ++f.support[cam];
      const Eigen::Vector3d p(static_cast<double>(red[i].x), static_cast<double>(red[i].y),
                              static_cast<double>(red[i].z));
      lo = lo.cwiseMin(p), hi = hi.cwiseMax(p), sum += p;
      const double gz = gantry_z_row.dot(p) + gantry_z0;
      z_lo = std::min(z_lo, gz), z_hi = std::max(z_hi, gz);
    }
    f.box_min_m = lo, f.box_max_m = hi;
    f.mean_m = sum / static_cast<double>(indices.size());
    f.centre_m = (lo + hi) / 2.0;
    if (config.centre == CentreEstimate::kEquator)
      f.centre_m.z() = EquatorDepth(red, indices, lo, hi);
    f.centre_mm = rig.GantryFromBase(f.centre_m);
    f.target.x_mm = static_cast<float>(f.centre_mm.x());
    f.target.y_mm = static_cast<float>(f.centre_mm.y());
    f.target.z_bottom_mm = static_cast<float>(z_lo);
    f.target.z_top_mm = static_cast<float>(z_hi);
    f.in_travel = controller::TargetInTravel(f.target, options.params);
    result.clusters.push_back(f);
  }
  auto by_base_y = [](const FruitCluster& a, const FruitCluster& b) {
    if (a.centre_m.y() != b.centre_m.y()) return a.centre_m.y() < b.centre_m.y();
    if (a.centre_m.x() != b.centre_m.x()) return a.centre_m.x() < b.centre_m.x();
    return a.centre_m.z() < b.centre_m.z();
  };
  auto by_gantry_x = [](const FruitCluster& a, const FruitCluster& b) {
    if (a.target.x_mm != b.target.x_mm) return a.target.x_mm < b.target.x_mm;
    return a.target.y_mm < b.target.y_mm;
  };
  if (config.order == HarvestOrder::kBaseY)
    std::stable_sort(result.clusters.begin(), result.clusters.end(), by_base_y);
  else
    std::stable_sort(result.clusters.begin(), result.clusters.end(), by_gantry_x);

  std::vector<std::string> outside, beyond;
  for (size_t k = 0; k < result.clusters.size(); ++k) {
    FruitCluster& f = result.clusters[k];
    const std::string where =
        fmt::format("{} at ({:.1f}, {:.1f}) mm, z {:.1f}–{:.1f} mm", k + 1, f.target.x_mm,
                    f.target.y_mm, f.target.z_bottom_mm, f.target.z_top_mm);
    if (!f.in_travel) {
      outside.push_back(where);
    } else if (result.targets.size() >= controller::config::kMaxTargets) {
      beyond.push_back(where);
    } else {
      f.target_row = static_cast<int>(result.targets.size());
      result.targets.push_back(f.target);
    }
  }
  if (!outside.empty()) {
    result.warnings.push_back(fmt::format(
        "{} cluster{} outside the gantry's travel with approach {} mm below and {} mm above, not "
        "targeted: {}",
        outside.size(), outside.size() == 1 ? "" : "s", options.params.approach_below_mm,
        options.params.approach_above_mm, fmt::join(outside, "; ")));
  }
  if (!beyond.empty()) {
    result.warnings.push_back(fmt::format(
        "{} cluster{} beyond the controller's {} targets, not targeted: {}", beyond.size(),
        beyond.size() == 1 ? "" : "s", controller::config::kMaxTargets, fmt::join(beyond, "; ")));
  }
  if (result.clusters.empty()) {
    result.warnings.push_back(fmt::format(
        "no fruit found: {} red points, {} groups smaller than {} points, {} larger than {}",
        result.red_points, result.dropped_small, config.cluster_min_points, result.dropped_large,
        config.cluster_max_points));
  }
  return result;
}

// ------------------------------------------------------------ outputs

OutputTable ClusterTable(const LocalizeResult& r) {
  OutputTable t;
  t.columns = {"cluster", "x_mm", "y_mm", "z_bottom_mm", "z_top_mm", "points"};
  for (const auto& c : r.cameras) t.columns.push_back(c.name + "_points");
  t.columns.insert(t.columns.end(), {"box_x_m", "box_y_m", "box_z_m", "in_travel", "target_row"});
  for (size_t k = 0; k < r.clusters.size(); ++k) {
    const FruitCluster& f = r.clusters[k];
    std::vector<Cell> row = {
        static_cast<long long>(k + 1),          static_cast<double>(f.target.x_mm),
        static_cast<double>(f.target.y_mm),     static_cast<double>(f.target.z_bottom_mm),
        static_cast<double>(f.target.z_top_mm), static_cast<long long>(f.points)};
    for (size_t s : f.support) row.emplace_back(static_cast<long long>(s));
    row.emplace_back(fmt::format("{:.4f}..{:.4f}", f.box_min_m.x(), f.box_max_m.x()));
    row.emplace_back(fmt::format("{:.4f}..{:.4f}", f.box_min_m.y(), f.box_max_m.y()));
    row.emplace_back(fmt::format("{:.4f}..{:.4f}", f.box_min_m.z(), f.box_max_m.z()));
    row.emplace_back(f.in_travel);
    row.emplace_back(f.target_row >= 0 ? Cell(static_cast<long long>(f.target_row + 1)) : Cell());
    t.AddRow(std::move(row));
  }
  return t;
}

namespace {

nlohmann::ordered_json Vec(const Eigen::Vector3d& v) {
  return nlohmann::ordered_json::array({v.x(), v.y(), v.z()});
}

nlohmann::ordered_json Vec(const std::array<float, 3>& v) {
  return nlohmann::ordered_json::array({v[0], v[1], v[2]});
}

nlohmann::ordered_json TargetJson(const controller::Target& t) {
  return {
      {"x_mm", t.x_mm}, {"y_mm", t.y_mm}, {"z_bottom_mm", t.z_bottom_mm}, {"z_top_mm", t.z_top_mm}};
}

}  // namespace

std::string LocalizeJson(const LocalizeResult& r) {
  nlohmann::ordered_json j;
  j["schema"] = "stemcut.localize/1";
  nlohmann::ordered_json config;
  for (const KeyEntry& k : kKeys)
    config[k.name] = nlohmann::ordered_json::parse(std::string(k.name) == "centre" ||
                                                           std::string(k.name) == "harvest_order"
                                                       ? "\"" + k.write(r.config) + "\""
                                                       : k.write(r.config));
  j["config"] = config;
  j["approach_below_mm"] = r.params.approach_below_mm;
  j["approach_above_mm"] = r.params.approach_above_mm;
  nlohmann::ordered_json cams = nlohmann::ordered_json::array();
  for (const CameraSummary& c : r.cameras) {
    cams.push_back({{"name", c.name},
                    {"source", c.source},
                    {"organised_pass", c.organised_pass},
                    {"points", c.points},
                    {"valid", c.valid},
                    {"nan_points", c.nan_points},
                    {"palette_points", c.palette_points},
                    {"palette_rgb", {c.palette_rgb[0], c.palette_rgb[1], c.palette_rgb[2]}},
                    {"red_points", c.red_points}});
  }
  j["cameras"] = cams;
  j["red_points"] = r.red_points;
  j["dropped_small"] = r.dropped_small;
  j["dropped_large"] = r.dropped_large;
  nlohmann::ordered_json clusters = nlohmann::ordered_json::array();
  for (size_t k = 0; k < r.clusters.size(); ++k) {
    const FruitCluster& f = r.clusters[k];
    nlohmann::ordered_json support;
    for (size_t c = 0; c < f.support.size(); ++c) support[r.cameras[c].name] = f.support[c];
    const Waypoints w = HarvestWaypoints(f.target, r.params);
    clusters.push_back(
        {{"cluster", k + 1},
         {"points", f.points},
         {"support", support},
         {"box_min_m", Vec(f.box_min_m)},
         {"box_max_m", Vec(f.box_max_m)},
         {"centroid_m", Vec(f.mean_m)},
         {"centre_m", Vec(f.centre_m)},
         {"centre_mm", Vec(f.centre_mm)},
         {"target", TargetJson(f.target)},
         {"in_travel", f.in_travel},
         {"target_row", f.target_row >= 0 ? nlohmann::ordered_json(f.target_row + 1) : nullptr},
         {"waypoints_mm",
          {{"below", Vec(w.below)}, {"above", Vec(w.above)}, {"retracted", Vec(w.retracted)}}}});
  }
  j["clusters"] = clusters;
  nlohmann::ordered_json targets = nlohmann::ordered_json::array();
  for (const auto& t : r.targets) targets.push_back(TargetJson(t));
  j["targets"] = targets;
  j["warnings"] = r.warnings;
  return j.dump(2) + "\n";
}

}  // namespace stemcut::localize
