// What the cameras give: coloured point clouds (metres, camera frame) and
// aligned colour + depth frames with their intrinsics (how RealSense frames
// are usually saved), and the one deprojection every path uses.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace stemcut::localize {

// A coloured point, metres in its cloud's frame. A point without a
// measurement has NaN coordinates (organised clouds keep their holes).
struct ColorPoint {
  float x = 0.0f, y = 0.0f, z = 0.0f;
  uint8_t r = 0, g = 0, b = 0;
};

struct PointCloud {
  std::string source;              // the file it came from, for messages
  uint32_t width = 0;              // points per row (all of them when unorganised)
  uint32_t height = 1;             // rows; > 1 when organised as an image grid
  std::vector<ColorPoint> points;  // width × height, row-major

  bool organised() const { return height > 1; }
};

// Pinhole intrinsics of the colour stream the depth is aligned to, in
// RealSense's terms (rs2_intrinsics): pixel (u, v) with u the column, centres
// at integer coordinates; the principal point (ppx, ppy) and focal lengths in
// pixels. Distortion is not modelled: RealSense's aligned streams of the D400
// series report zero coefficients, and a file with non-zero ones is refused.
struct Intrinsics {
  int width = 0;
  int height = 0;
  double fx = 0.0, fy = 0.0;
  double ppx = 0.0, ppy = 0.0;

  bool Validate(std::string* error) const;
};

// An RGB-D frame: 8-bit RGB and 16-bit depth on the same pixel grid.
struct RgbdFrame {
  std::string source;  // the file it came from, for messages
  Intrinsics intrinsics;
  double depth_scale_m = 0.001;  // metres per depth unit (the D415's default is 1 mm)
  std::vector<uint16_t> depth;   // width × height, row-major; 0 = no measurement
  std::vector<uint8_t> rgb;      // width × height × 3, row-major

  size_t pixels() const {
    return static_cast<size_t>(intrinsics.width) * static_cast<size_t>(intrinsics.height);
  }
};

// Deprojection of a frame's pixels, as the RealSense SDK does it for an
// undistorted stream: z = depth · scale, x = z · (u − ppx) / fx,
// y = z · (v − ppy) / fy, in single precision. The per-column and per-row
// factors are computed once; every path (frame → cloud, the organised
// localization pass) deprojects through this table, so they agree bit for bit.
class Deprojection {
 public:
  explicit Deprojection(const RgbdFrame& frame);

  ColorPoint Point(const RgbdFrame& frame, size_t u, size_t v) const {
    const size_t i = v * width_ + u;
    const float z = scale_ * static_cast<float>(frame.depth[i]);
    ColorPoint p;
    p.x = z * column_[u];
    p.y = z * row_[v];
    p.z = z;
    p.r = frame.rgb[3 * i];
    p.g = frame.rgb[3 * i + 1];
    p.b = frame.rgb[3 * i + 2];
    return p;
  }

 private:
  size_t width_ = 0;
  float scale_ = 0.0f;
  std::vector<float> column_, row_;
};

// The frame as an organised cloud in the camera frame: pixels without depth
// become NaN points.
PointCloud FrameToCloud(const RgbdFrame& frame);

}  // namespace stemcut::localize
