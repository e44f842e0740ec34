#include "stemcut/synth/rgbd_scene.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "stemcut/core/random.h"

namespace stemcut::synth {

const LightingPreset& Preset(Lighting lighting) {
  for (const LightingPreset& p : kLightingPresets) {
    if (p.lighting == lighting) return p;
  }
  return kLightingPresets[0];
}

const LightingPreset* FindLighting(std::string_view name) {
  for (const LightingPreset& p : kLightingPresets) {
    if (name == p.name) return &p;
  }
  return nullptr;
}

std::string LightingNames() {
  std::string out;
  for (const LightingPreset& p : kLightingPresets)
    out += (out.empty() ? "" : ", ") + std::string(p.name);
  return out;
}

bool RgbdSceneOptions::Validate(std::string* error) const {
  if (width < 16 || height < 16 || width > 4096 || height > 4096) {
    *error = "the frame size must be between 16 and 4096 pixels on each side";
    return false;
  }
  if (!(fx_px_at_1280 > 0.0) || !(depth_scale_m > 0.0 && depth_scale_m <= 0.01) ||
      !(baseline_m > 0.0) || !(depth_subpixel >= 0.0) ||
      !(min_depth_m >= 0.0 && min_depth_m < max_depth_m) || !(dropout >= 0.0 && dropout < 1.0) ||
      leaves < 0) {
    *error =
        "camera model: expected fx > 0, depth scale in (0, 0.01] m, baseline > 0, subpixel ≥ 0, 0 "
        "≤ min depth < max depth, dropout in [0, 1) and leaves ≥ 0";
    return false;
  }
  for (const SynthFruit& f : fruit) {
    if (!(f.radius_m > 0.0 && f.half_height_m > 0.0) || !f.centre_m.allFinite()) {
      *error = "every fruit needs a finite centre and positive radius and half height";
      return false;
    }
  }
  return true;
}

namespace {

using Eigen::Vector3d;

Eigen::Matrix3d Yaw(double degrees) {
  return Eigen::AngleAxisd(degrees * M_PI / 180.0, Vector3d::UnitY()).toRotationMatrix();
}

}  // namespace

localize::Rig DefaultRig() {
  localize::Rig rig;
  rig.source = "synthetic default rig";
  for (const auto& [name, x, yaw] :
       {std::tuple{"cam1", -0.2, 12.0}, std::tuple{"cam2", 0.2, -12.0}}) {
    localize::RigCamera c;
    c.name = name;
    c.base_from_camera.rotation = Yaw(yaw);
    c.base_from_camera.translation = Vector3d(x, -0.03, -0.2);
    rig.cameras.push_back(c);
  }
  rig.gantry_from_base.rotation << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  rig.gantry_from_base.translation = Vector3d(231.0, -450.0, 196.0);
  return rig;
}

namespace {

enum class Material {
  kNone,
  kRipe,
  kUnripeWhite,
  kUnripeGreen,
  kCalyx,
  kStem,
  kLeaf,
  kTable,
  kWall,
  kFloor,
  kPalette,
  kLever
};

struct Surface {
  Vector3d albedo;
  double specular;   // strength of the highlight
  double shininess;  // its Blinn-Phong exponent
};

Surface SurfaceOf(Material m) {
  switch (m) {
    case Material::kRipe:
      return {{0.72, 0.07, 0.09}, 0.30, 60.0};
    case Material::kUnripeWhite:
      return {{0.78, 0.80, 0.62}, 0.25, 60.0};
    case Material::kUnripeGreen:
      return {{0.42, 0.66, 0.28}, 0.25, 60.0};
    case Material::kCalyx:
      return {{0.20, 0.45, 0.12}, 0.05, 20.0};
    case Material::kStem:
      return {{0.35, 0.55, 0.20}, 0.05, 20.0};
    case Material::kLeaf:
      return {{0.12, 0.38, 0.08}, 0.10, 30.0};
    case Material::kTable:
      return {{0.62, 0.62, 0.60}, 0.05, 10.0};
    case Material::kWall:
      return {{0.45, 0.47, 0.44}, 0.0, 1.0};
    case Material::kFloor:
      return {{0.30, 0.28, 0.26}, 0.0, 1.0};
    case Material::kPalette:
      return {{0.70, 0.09, 0.11}, 0.03, 10.0};
    case Material::kLever:
      return {{0.35, 0.35, 0.37}, 0.10, 20.0};
    case Material::kNone:
      break;
  }
  return {{0.0, 0.0, 0.0}, 0.0, 1.0};
}

struct Primitive {
  enum class Kind { kEllipsoid, kCylinderY, kDisc, kBox } kind = Kind::kBox;
  Vector3d centre = Vector3d::Zero();
  Vector3d radii =
      Vector3d::Ones();  // ellipsoid semi-axes / box half sizes / cylinder (radius, y0, y1)
  Vector3d normal = Vector3d::UnitZ(), axis1 = Vector3d::UnitX(),
           axis2 = Vector3d::UnitY();  // disc
  double a = 0.0, b = 0.0;             // disc semi-axes
  Material material = Material::kNone;
  int fruit = -1;  // the fruit it belongs to (body only)
  Vector3d albedo = Vector3d::Zero();
  uint64_t texture = 0;  // fruit texture seed
  Vector3d lo, hi;       // bounding box

  // Nearest t > 0 with o + t·d on the surface, and its normal; false when none.
  bool Intersect(const Vector3d& o, const Vector3d& d, double* t_out, Vector3d* n_out) const {
    switch (kind) {
      case Kind::kEllipsoid: {
        const Vector3d oc = (o - centre).cwiseQuotient(radii), dd = d.cwiseQuotient(radii);
        const double A = dd.squaredNorm(), B = oc.dot(dd), C = oc.squaredNorm() - 1.0;
        const double disc = B * B - A * C;
        if (disc < 0.0) return false;
        const double s = std::sqrt(disc);
        double t = (-B - s) / A;
        if (t <= 1e-9) t = (-B + s) / A;
        if (t <= 1e-9) return false;
        *t_out = t;
        *n_out = ((o + t * d - centre).cwiseQuotient(radii.cwiseProduct(radii))).normalized();
        return true;
      }
      case Kind::kCylinderY: {
        const double ox = o.x() - centre.x(), oz = o.z() - centre.z();
        const double A = d.x() * d.x() + d.z() * d.z();
        if (A < 1e-18) return false;
        const double B = ox * d.x() + oz * d.z(), C = ox * ox + oz * oz - radii.x() * radii.x();
        const double disc = B * B - A * C;
        if (disc < 0.0) return false;
        const double s = std::sqrt(disc);
        for (double t : {(-B - s) / A, (-B + s) / A}) {
          if (t <= 1e-9) continue;
          const double y = o.y() + t * d.y();
          if (y < radii.y() || y > radii.z()) continue;
          *t_out = t;
          *n_out = Vector3d(ox + t * d.x(), 0.0, oz + t * d.z()).normalized();
          return true;
        }
        return false;
      }
      case Kind::kDisc: {
        const double dn = d.dot(normal);
        if (std::fabs(dn) < 1e-12) return false;
        const double t = (centre - o).dot(normal) / dn;
        if (t <= 1e-9) return false;
        const Vector3d q = o + t * d - centre;
        const double u = q.dot(axis1) / a, v = q.dot(axis2) / b;
        if (u * u + v * v > 1.0) return false;
        *t_out = t;
        *n_out = dn < 0.0 ? normal : Vector3d(-normal);
        return true;
      }
      case Kind::kBox: {
        double t0 = -INFINITY, t1 = INFINITY;
        int axis0 = 0;
        for (int k = 0; k < 3; ++k) {
          const double lo_k = centre(k) - radii(k), hi_k = centre(k) + radii(k);
          if (std::fabs(d(k)) < 1e-15) {
            if (o(k) < lo_k || o(k) > hi_k) return false;
            continue;
          }
          double ta = (lo_k - o(k)) / d(k), tb = (hi_k - o(k)) / d(k);
          if (ta > tb) std::swap(ta, tb);
          if (ta > t0) t0 = ta, axis0 = k;
          t1 = std::min(t1, tb);
        }
        if (t0 > t1 || t0 <= 1e-9) return false;
        *t_out = t0;
        Vector3d n = Vector3d::Zero();
        n(axis0) = d(axis0) > 0 ? -1.0 : 1.0;
        *n_out = n;
        return true;
      }
    }
    return false;
  }
};

void Bound(Primitive* p) {
  switch (p->kind) {
    case Primitive::Kind::kEllipsoid:
    case Primitive::Kind::kBox:
      p->lo = p->centre - p->radii, p->hi = p->centre + p->radii;
      break;
    case Primitive::Kind::kCylinderY:
      p->lo = Vector3d(p->centre.x() - p->radii.x(), p->radii.y(), p->centre.z() - p->radii.x());
      p->hi = Vector3d(p->centre.x() + p->radii.x(), p->radii.z(), p->centre.z() + p->radii.x());
      break;
    case Primitive::Kind::kDisc: {
      const Vector3d e = (p->a * p->axis1).cwiseAbs() + (p->b * p->axis2).cwiseAbs();
      p->lo = p->centre - e, p->hi = p->centre + e;
      break;
    }
  }
}

Primitive Box(const Vector3d& lo, const Vector3d& hi, Material m) {
  Primitive p;
  p.kind = Primitive::Kind::kBox;
  p.centre = (lo + hi) / 2.0, p.radii = (hi - lo) / 2.0;
  p.material = m;
  p.albedo = SurfaceOf(m).albedo;
  Bound(&p);
  return p;
}

uint64_t Mix(uint64_t x) {  // splitmix64
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

double Unit(uint64_t h) {
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

// The fruit's texture at a point (relative to its centre): achenes (seeds)
// as yellow dots about 1.2 mm across, 3 mm apart, and a slight albedo variation.
Vector3d FruitAlbedo(const Primitive& p, const Vector3d& local) {
  constexpr double kCell = 0.003, kSeedRadius = 0.0006;
  const Vector3d cell = (local / kCell).array().floor();
  double nearest2 = INFINITY;
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        const Vector3d c = cell + Vector3d(dx, dy, dz);
        uint64_t h =
            Mix(p.texture ^
                Mix(static_cast<uint64_t>(static_cast<int64_t>(c.x()) + 4096) * 73856093ULL ^
                    static_cast<uint64_t>(static_cast<int64_t>(c.y()) + 4096) * 19349663ULL ^
                    static_cast<uint64_t>(static_cast<int64_t>(c.z()) + 4096) * 83492791ULL));
        const double jx = Unit(h), jy = Unit(Mix(h)), jz = Unit(Mix(h + 1));
        const Vector3d seed = (c + Vector3d(jx, jy, jz)) * kCell;
        nearest2 = std::min(nearest2, (seed - local).squaredNorm());
      }
    }
  }
  if (nearest2 < kSeedRadius * kSeedRadius) return {0.80, 0.66, 0.25};
  const double v =
      0.94 +
      0.12 * Unit(Mix(p.texture + 7 +
                      static_cast<uint64_t>(static_cast<int64_t>(cell.x() / 2) * 31 +
                                            static_cast<int64_t>(cell.y() / 2) * 17 +
                                            static_cast<int64_t>(cell.z() / 2) * 7 + 100000)));
  return p.albedo * v;
}

struct SceneGeometry {
  std::vector<Primitive> primitives;
};

SceneGeometry BuildGeometry(const RgbdSceneOptions& o, Random& rng) {
  SceneGeometry g;
  auto& prims = g.primitives;
  constexpr double kTableTop = -0.20, kTableBottom = -0.07;
  // Table (gutter), wall, floor.
  prims.push_back(Box({-0.8, kTableTop, 0.645}, {0.8, kTableBottom, 1.0}, Material::kTable));
  prims.push_back(Box({-3.0, -2.0, 1.30}, {3.0, 2.0, 1.35}, Material::kWall));
  prims.push_back(Box({-3.0, 0.90, -0.5}, {3.0, 0.95, 1.35}, Material::kFloor));
  if (o.palette) {
    Primitive card = Box({-0.10, 0.09, 0.325}, {-0.06, 0.12, 0.328}, Material::kPalette);
    card.albedo = o.palette_rgb;
    prims.push_back(card);
    prims.push_back(Box({-0.095, 0.12, 0.328}, {-0.065, 0.13, 0.55}, Material::kLever));
  }
  for (size_t i = 0; i < o.fruit.size(); ++i) {
    const SynthFruit& f = o.fruit[i];
    Primitive body;
    body.kind = Primitive::Kind::kEllipsoid;
    body.centre = f.centre_m;
    body.radii = Vector3d(f.radius_m, f.half_height_m, f.radius_m);
    body.fruit = static_cast<int>(i);
    body.texture = Mix(o.seed * 1000003ULL + i);
    if (f.ripe) {
      body.material = Material::kRipe;
      body.albedo =
          Vector3d(rng.Uniform(0.62, 0.78), rng.Uniform(0.05, 0.09), rng.Uniform(0.06, 0.10));
    } else {
      body.material = rng.Uniform() < 0.5 ? Material::kUnripeWhite : Material::kUnripeGreen;
      body.albedo = SurfaceOf(body.material).albedo * rng.Uniform(0.92, 1.05);
    }
    Bound(&body);
    prims.push_back(body);
    // The calyx: a flat green cap on the top pole; the stem up to the table.
    Primitive calyx;
    calyx.kind = Primitive::Kind::kEllipsoid;
    const double top = f.centre_m.y() - f.half_height_m;
    calyx.centre = Vector3d(f.centre_m.x(), top + 0.05 * f.half_height_m, f.centre_m.z());
    calyx.radii = Vector3d(0.75 * f.radius_m, 0.18 * f.half_height_m, 0.75 * f.radius_m);
    calyx.material = Material::kCalyx;
    calyx.albedo = SurfaceOf(Material::kCalyx).albedo;
    Bound(&calyx);
    prims.push_back(calyx);
    Primitive stem;
    stem.kind = Primitive::Kind::kCylinderY;
    stem.centre = Vector3d(f.centre_m.x(), 0.0, f.centre_m.z());
    stem.radii = Vector3d(0.0011, kTableTop, top - 0.1 * f.half_height_m);
    stem.material = Material::kStem;
    stem.albedo = SurfaceOf(Material::kStem).albedo;
    Bound(&stem);
    prims.push_back(stem);
  }
  // Leaves behind (z 0.64–0.70) and above the fruit: they never hide one from the cameras.
  for (int k = 0; k < o.leaves; ++k) {
    Primitive leaf;
    leaf.kind = Primitive::Kind::kDisc;
    leaf.centre =
        Vector3d(rng.Uniform(-0.27, 0.27), rng.Uniform(-0.085, -0.02), rng.Uniform(0.645, 0.70));
    const double tilt = rng.Uniform(-0.7, 0.7), turn = rng.Uniform(-0.6, 0.6);
    leaf.normal = (Eigen::AngleAxisd(tilt, Vector3d::UnitX()) *
                   Eigen::AngleAxisd(turn, Vector3d::UnitY()) * Vector3d(0, 0, -1))
                      .normalized();
    leaf.axis1 = leaf.normal.cross(Vector3d::UnitY()).normalized();
    leaf.axis2 = leaf.normal.cross(leaf.axis1).normalized();
    leaf.a = rng.Uniform(0.030, 0.045), leaf.b = rng.Uniform(0.015, 0.025);
    leaf.material = Material::kLeaf;
    leaf.albedo = SurfaceOf(Material::kLeaf).albedo * rng.Uniform(0.85, 1.15);
    Bound(&leaf);
    prims.push_back(leaf);
  }
  return g;
}

struct Hit {
  double t = INFINITY;
  int primitive = -1;
  Vector3d normal = Vector3d::Zero();
};

}  // namespace

RenderedScene RenderRgbdScene(const RgbdSceneOptions& o, const localize::Rig& rig) {
  std::string error;
  if (!o.Validate(&error)) throw std::invalid_argument("RenderRgbdScene: " + error);
  Random rng(o.seed);
  const SceneGeometry geometry = BuildGeometry(o, rng);
  const auto& prims = geometry.primitives;
  const LightingPreset& light = Preset(o.lighting);
  const Vector3d to_light = Vector3d(0.15, -0.75, -0.65).normalized();  // from above, in front
  const Vector3d illuminant(light.illuminant[0], light.illuminant[1], light.illuminant[2]);

  RenderedScene out;
  out.truth.lighting = light.name;
  out.truth.seed = o.seed;
  for (const SynthFruit& f : o.fruit) {
    localize::TruthFruit t;
    t.centre_m = f.centre_m;
    t.semi_axes_m = Vector3d(f.radius_m, f.half_height_m, f.radius_m);
    t.ripe = f.ripe;
    t.visible_pixels.assign(rig.cameras.size(), 0);
    out.truth.fruit.push_back(t);
  }
  const double scale = o.width / 1280.0;
  localize::Intrinsics in;
  in.width = o.width, in.height = o.height;
  in.fx = in.fy = o.fx_px_at_1280 * scale;
  in.ppx = (o.width - 1) / 2.0, in.ppy = (o.height - 1) / 2.0;
  const double depth_noise_k = o.depth_subpixel / (in.fx * o.baseline_m);  // σ_z = k z²

  for (size_t cam = 0; cam < rig.cameras.size(); ++cam) {
    const localize::RigidTransform& T = rig.cameras[cam].base_from_camera;
    const localize::RigidTransform camera_from_base = T.Inverse();
    const Vector3d origin = T.translation;
    const size_t w = static_cast<size_t>(o.width), h = static_cast<size_t>(o.height);
    std::vector<Hit> hits(w * h);
    for (size_t k = 0; k < prims.size(); ++k) {
      const Primitive& p = prims[k];
      // The pixels whose rays can meet its bounding box.
      size_t u0 = 0, u1 = w, v0 = 0, v1 = h;
      double ulo = INFINITY, uhi = -INFINITY, vlo = INFINITY, vhi = -INFINITY;
      bool behind = false;
      for (int c = 0; c < 8; ++c) {
        const Vector3d corner((c & 1) ? p.hi.x() : p.lo.x(), (c & 2) ? p.hi.y() : p.lo.y(),
                              (c & 4) ? p.hi.z() : p.lo.z());
        const Vector3d q = camera_from_base.Apply(corner);
        if (q.z() < 0.01) {
          behind = true;
          break;
        }
        const double u = in.fx * q.x() / q.z() + in.ppx, v = in.fy * q.y() / q.z() + in.ppy;
        ulo = std::min(ulo, u), uhi = std::max(uhi, u), vlo = std::min(vlo, v),
        vhi = std::max(vhi, v);
      }
      if (!behind) {
        auto clip = [](double x, size_t n) {
          return static_cast<size_t>(std::clamp(x, 0.0, static_cast<double>(n)));
        };
        u0 = clip(std::floor(ulo) - 1, w), u1 = clip(std::ceil(uhi) + 2, w);
        v0 = clip(std::floor(vlo) - 1, h), v1 = clip(std::ceil(vhi) + 2, h);
      }
      for (size_t v = v0; v < v1; ++v) {
        for (size_t u = u0; u < u1; ++u) {
          const Vector3d d = T.rotation * Vector3d((static_cast<double>(u) - in.ppx) / in.fx,
                                                   (static_cast<double>(v) - in.ppy) / in.fy, 1.0);
          double t;
          Vector3d n;
          Hit& hit = hits[v * w + u];
          if (p.Intersect(origin, d, &t, &n) && t < hit.t) hit = {t, static_cast<int>(k), n};
        }
      }
    }
    // Camera colour gains: each camera's own white balance and exposure.
    const Vector3d gain(rng.Uniform(0.95, 1.05), rng.Uniform(0.95, 1.05), rng.Uniform(0.95, 1.05));
    localize::RgbdFrame frame;
    frame.source = rig.cameras[cam].name;
    frame.intrinsics = in;
    frame.depth_scale_m = o.depth_scale_m;
    frame.depth.assign(w * h, 0);
    frame.rgb.assign(w * h * 3, 0);
    for (size_t v = 0; v < h; ++v) {
      for (size_t u = 0; u < w; ++u) {
        const size_t i = v * w + u;
        const Hit& hit = hits[i];
        Vector3d radiance = Vector3d::Zero();
        if (hit.primitive >= 0) {
          const Primitive& p = prims[static_cast<size_t>(hit.primitive)];
          const Vector3d d = T.rotation * Vector3d((static_cast<double>(u) - in.ppx) / in.fx,
                                                   (static_cast<double>(v) - in.ppy) / in.fy, 1.0);
          const Vector3d point = origin + hit.t * d;
          Vector3d n = hit.normal;
          const Vector3d view = -d.normalized();
          if (n.dot(view) < 0.0) n = -n;
          const Surface s = SurfaceOf(p.material);
          const Vector3d albedo = p.fruit >= 0 ? FruitAlbedo(p, point - p.centre) : p.albedo;
          const double diffuse = std::max(0.0, n.dot(to_light));
          const double shade = light.ambient + (1.0 - light.ambient) * diffuse;
          const double spec =
              s.specular *
              std::pow(std::max(0.0, n.dot((to_light + view).normalized())), s.shininess) *
              (1.0 - light.ambient);
          radiance = (albedo * shade + Vector3d::Constant(spec)).cwiseProduct(illuminant);
          if (p.fruit >= 0) ++out.truth.fruit[static_cast<size_t>(p.fruit)].visible_pixels[cam];
          // Depth: the camera-frame z of the point, with stereo noise, quantised.
          const double z = hit.t;
          const bool dropped = rng.Uniform() < o.dropout;
          if (z >= o.min_depth_m && z <= o.max_depth_m && !dropped) {
            const double measured = z + depth_noise_k * z * z * rng.Normal();
            const double units = std::round(measured / o.depth_scale_m);
            if (units >= 1.0 && units <= 65535.0) frame.depth[i] = static_cast<uint16_t>(units);
          }
        }
        for (int c = 0; c < 3; ++c) {
          const double linear = std::clamp(light.brightness * gain(c) * radiance(c), 0.0, 1.0);
          const double level =
              255.0 * std::pow(linear, 1.0 / 2.2) + light.noise_levels * rng.Normal();
          frame.rgb[3 * i + static_cast<size_t>(c)] =
              static_cast<uint8_t>(std::clamp(std::round(level), 0.0, 255.0));
        }
      }
    }
    out.frames.push_back(std::move(frame));
  }
  return out;
}

std::vector<SynthFruit> RandomFruitRow(uint64_t seed, int ripe, int unripe, double min_gap_m) {
  Random rng(seed);
  std::vector<SynthFruit> fruit;
  const int total = ripe + unripe;
  for (int k = 0; k < total; ++k) {
    for (int attempt = 0; attempt < 2000; ++attempt) {
      SynthFruit f;
      f.radius_m = rng.Uniform(0.012, 0.016);
      f.half_height_m = f.radius_m * rng.Uniform(1.1, 1.35);
      f.centre_m =
          Vector3d(rng.Uniform(-0.21, 0.21), rng.Uniform(-0.01, 0.03), rng.Uniform(0.59, 0.615));
      f.ripe = k < ripe;
      bool clear = true;
      for (const SynthFruit& g : fruit) {
        clear = clear &&
                (f.centre_m - g.centre_m).norm() - f.half_height_m - g.half_height_m >= min_gap_m;
      }
      if (clear) {
        fruit.push_back(f);
        break;
      }
    }
  }
  return fruit;
}

std::vector<SynthFruit> FruitAtTargets(const std::vector<controller::Target>& targets,
                                       const localize::Rig& rig, double width_ratio) {
  std::vector<SynthFruit> fruit;
  for (const controller::Target& t : targets) {
    SynthFruit f;
    const Vector3d centre_mm(
        t.x_mm, t.y_mm,
        (static_cast<double>(t.z_bottom_mm) + static_cast<double>(t.z_top_mm)) / 2.0);
    f.centre_m = rig.BaseFromGantry(centre_mm);
    f.half_height_m =
        (static_cast<double>(t.z_top_mm) - static_cast<double>(t.z_bottom_mm)) / 2000.0;
    f.radius_m = width_ratio * f.half_height_m;
    fruit.push_back(f);
  }
  return fruit;
}

std::vector<SceneSuiteEntry> StandardSceneSuite(int scenes, uint64_t seed, int width, int height) {
  std::vector<SceneSuiteEntry> suite;
  Random rng(seed);
  constexpr size_t kPresets = sizeof(kLightingPresets) / sizeof(kLightingPresets[0]);
  for (int i = 0; i < scenes; ++i) {
    SceneSuiteEntry e;
    const LightingPreset& preset = kLightingPresets[static_cast<size_t>(i) % kPresets];
    e.options.lighting = preset.lighting;
    e.options.seed = seed * 1000 + static_cast<uint64_t>(i);
    e.options.width = width, e.options.height = height;
    const int ripe = 4 + static_cast<int>(rng.Below(5)),
              unripe = 1 + static_cast<int>(rng.Below(3));
    e.options.fruit = RandomFruitRow(e.options.seed, ripe, unripe);
    e.name = fmt::format("scene_{:03d}_{}", i, preset.name);
    suite.push_back(std::move(e));
  }
  return suite;
}

}  // namespace stemcut::synth
