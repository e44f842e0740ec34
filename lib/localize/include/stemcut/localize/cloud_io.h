// Reading and writing camera data. Every malformed file is an InputError
// naming the file, the header line or the point, and what was expected.
//
//   PLY  `format ascii 1.0` or `binary_little_endian 1.0` (what RealSense's
//        tools export). The `vertex` element must have x, y, z (float or
//        double) and red, green, blue (uchar); other vertex properties
//        (normals, alpha, ...) and other elements (faces) are skipped.
//   PCD  version 0.7 (PCL), DATA ascii, binary or binary_compressed, fields
//        x y z (F 4) and rgb or rgba (packed in a float or an unsigned int);
//        an organised cloud (HEIGHT > 1) keeps its grid.
//   RGB-D a YAML camera file naming an 8-bit RGB (or RGBA) PNG and a 16-bit
//        grayscale depth PNG of the same size, with RealSense's intrinsics
//        and the depth scale:
//            color: cam1_color.png        # relative to the YAML file
//            depth: cam1_depth.png
//            width: 1280
//            height: 720
//            fx: 920.0
//            fy: 920.0
//            ppx: 640.0
//            ppy: 360.0
//            depth_scale_m: 0.001          # metres per depth unit
//            model: none                   # optional; distortion is not modelled
//            coeffs: [0, 0, 0, 0, 0]       # optional; must be zeros
#pragma once

#include <string>
#include <variant>
#include <vector>

#include "stemcut/localize/cloud.h"

namespace stemcut::localize {

enum class PlyEncoding { kAscii, kBinaryLittleEndian };
enum class PcdEncoding { kAscii, kBinary };

PointCloud ReadPly(const std::string& path);
// Only the points with finite coordinates are written (as RealSense does).
std::string PlyBytes(const PointCloud& cloud, PlyEncoding encoding);

PointCloud ReadPcd(const std::string& path);
// Organised clouds stay organised, with their NaN points.
std::string PcdBytes(const PointCloud& cloud, PcdEncoding encoding);

// Reads a camera YAML and the two PNGs it names.
RgbdFrame ReadRgbd(const std::string& camera_yaml);
// Writes `<stem>.yaml`, `<stem>_color.png` and `<stem>_depth.png` in `dir`;
// returns the YAML's path.
std::string WriteRgbd(const RgbdFrame& frame, const std::string& dir, const std::string& stem);

// One camera's data: a cloud or a frame (kept organised for the fast path).
struct CameraData {
  std::variant<PointCloud, RgbdFrame> data;
  const std::string& source() const;
};

// By extension: .ply, .pcd, or .yaml/.yml (an RGB-D camera file).
CameraData ReadCamera(const std::string& path);

// The files a camera path stands for: itself, and for an RGB-D camera file
// the two PNGs it names (for provenance digests), named relative to `path`'s
// directory. The file itself is read from `open_path` when given (a caller
// that names files relative to another directory than the working one).
std::vector<std::string> CameraFiles(const std::string& path, const std::string& open_path = "");

}  // namespace stemcut::localize
