#include "stemcut/localize/cloud.h"

#include <cmath>
#include <limits>

namespace stemcut::localize {

bool Intrinsics::Validate(std::string* error) const {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384) {
    *error = "image size must be between 1 and 16384 pixels on each side";
    return false;
  }
  if (!(fx > 0.0) || !(fy > 0.0) || !std::isfinite(fx) || !std::isfinite(fy)) {
    *error = "focal lengths fx and fy must be positive numbers of pixels";
    return false;
  }
  if (!std::isfinite(ppx) || !std::isfinite(ppy)) {
    *error = "the principal point ppx, ppy must be finite";
    return false;
  }
  return true;
}

Deprojection::Deprojection(const RgbdFrame& frame)
    : width_(static_cast<size_t>(frame.intrinsics.width)),
      scale_(static_cast<float>(frame.depth_scale_m)) {
  const Intrinsics& in = frame.intrinsics;
  column_.resize(static_cast<size_t>(in.width));
  row_.resize(static_cast<size_t>(in.height));
  for (int u = 0; u < in.width; ++u)
    column_[static_cast<size_t>(u)] = static_cast<float>((u - in.ppx) / in.fx);
  for (int v = 0; v < in.height; ++v)
    row_[static_cast<size_t>(v)] = static_cast<float>((v - in.ppy) / in.fy);
}

PointCloud FrameToCloud(const RgbdFrame& frame) {
  PointCloud cloud;
  cloud.source = frame.source;
  cloud.width = static_cast<uint32_t>(frame.intrinsics.width);
  cloud.height = static_cast<uint32_t>(frame.intrinsics.height);
  cloud.points.resize(frame.pixels());
  const Deprojection deproject(frame);
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  size_t i = 0;
  for (size_t v = 0; v < cloud.height; ++v) {
    for (size_t u = 0; u < cloud.width; ++u, ++i) {
      if (frame.depth[i] == 0) {
        ColorPoint p;
        p.x = p.y = p.z = kNaN;
        p.r = frame.rgb[3 * i], p.g = frame.rgb[3 * i + 1], p.b = frame.rgb[3 * i + 2];
        cloud.points[i] = p;
      } else {
        cloud.points[i] = deproject.Point(frame, u, v);
      }
    }
  }
  return cloud;
}

}  // namespace stemcut::localize
