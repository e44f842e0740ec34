// Camera files: round trips that keep every bit, files written by hand as
// RealSense's and PCL's tools write them, and every malformed case a clear
// InputError naming the file and the line.
#include "stemcut/localize/cloud_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>

#include "stemcut/core/atomic_file.h"
#include "stemcut/core/random.h"
#include "test_util.h"

namespace stemcut::localize {
namespace {

namespace fs = std::filesystem;
using stemcut::testing::InputErrorMessage;
using stemcut::testing::ScratchDir;
using stemcut::testing::WriteText;

PointCloud RandomCloud(uint64_t seed, uint32_t width, uint32_t height, double nan_share) {
  Random rng(seed);
  PointCloud c;
  c.width = width, c.height = height;
  c.points.resize(static_cast<size_t>(width) * height);
  for (auto& p : c.points) {
    if (rng.Uniform() < nan_share) {
      p.x = p.y = p.z = NAN;
    } else {
      p.x = static_cast<float>(rng.Uniform(-1, 1)), p.y = static_cast<float>(rng.Uniform(-1, 1));
      p.z = static_cast<float>(rng.Uniform(0.2, 3));
    }
    p.r = static_cast<uint8_t>(rng.Below(256)), p.g = static_cast<uint8_t>(rng.Below(256));
    p.b = static_cast<uint8_t>(rng.Below(256));
  }
  return c;
}

std::string Show(const ColorPoint& p) {
  return "(" + std::to_string(p.x) + ", " + std::to_string(p.y) + ", " + std::to_string(p.z) +
         ") rgb " + std::to_string(p.r) + " " + std::to_string(p.g) + " " + std::to_string(p.b);
}

// The same bits for x, y and z (both x NaN: no measurement), the same colour.
::testing::AssertionResult SamePoint(const ColorPoint& a, const ColorPoint& b) {
  const bool both_nan = std::isnan(a.x) && std::isnan(b.x);
  if ((both_nan || (std::memcmp(&a.x, &b.x, 4) == 0 && std::memcmp(&a.y, &b.y, 4) == 0 &&
                    std::memcmp(&a.z, &b.z, 4) == 0)) &&
      a.r == b.r && a.g == b.g && a.b == b.b)
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << Show(a) << " is not " << Show(b);
}

std::vector<ColorPoint> Finite(const PointCloud& c) {
  std::vector<ColorPoint> out;
  for (const auto& p : c.points) {
    if (std::isfinite(p.x)) out.push_back(p);
  }
  return out;
}

TEST(LocalizeIo, PlyRoundTripsKeepEveryBitOfTheFinitePoints) {
  const auto dir = ScratchDir("localize_ply_round_trip");
  const PointCloud c = RandomCloud(1, 300, 1, 0.1);
  for (PlyEncoding e : {PlyEncoding::kAscii, PlyEncoding::kBinaryLittleEndian}) {
    const std::string path = (dir / (e == PlyEncoding::kAscii ? "a.ply" : "b.ply")).string();
    WriteFileAtomic(path, PlyBytes(c, e));
    const PointCloud back = ReadPly(path);
    const auto want = Finite(c);
    ASSERT_EQ(back.points.size(), want.size());
    EXPECT_EQ(back.height, 1u);
    for (size_t i = 0; i < want.size(); ++i) EXPECT_TRUE(SamePoint(back.points[i], want[i])) << i;
  }
}

TEST(LocalizeIo, PlyAsRealSenseWritesItWithNormalsFacesAndCrLf) {
  // The realsense-viewer export: a comment, x y z, normals, colours, and a face element.
  const auto dir = ScratchDir("localize_ply_realsense");
  const std::string path = WriteText(
      dir / "rs.ply",
      "ply\r\nformat ascii 1.0\r\ncomment pointcloud saved from Realsense Viewer\r\n"
      "element vertex 2\r\nproperty float32 x\r\nproperty float32 y\r\nproperty float32 z\r\n"
      "property float32 nx\r\nproperty float32 ny\r\nproperty float32 nz\r\n"
      "property uchar red\r\nproperty uchar green\r\nproperty uchar blue\r\n"
      "element face 1\r\nproperty list uchar int vertex_indices\r\nend_header\r\n"
      "0.125 -0.5 0.75 0 0 1 200 30 40\r\n-1e-3 2.5 1 0 1 0 0 255 7\r\n3 0 1 1\r\n");
  const PointCloud c = ReadPly(path);
  ASSERT_EQ(c.points.size(), 2u);
  EXPECT_TRUE(SamePoint(c.points[0], {0.125f, -0.5f, 0.75f, 200, 30, 40}));
  EXPECT_TRUE(SamePoint(c.points[1], {-0.001f, 2.5f, 1.0f, 0, 255, 7}));
}

TEST(LocalizeIo, BinaryPlyWithDoublesAndAnElementBeforeTheVertices) {
  const auto dir = ScratchDir("localize_ply_binary_layout");
  std::string bytes =
      "ply\nformat binary_little_endian 1.0\nelement camera 1\nproperty list uchar float view\n"
      "element vertex 1\nproperty uchar alpha\nproperty double x\nproperty double y\nproperty "
      "double z\n"
      "property uchar blue\nproperty uchar green\nproperty uchar red\nend_header\n";
  const uint8_t count = 2;
  const float view[2] = {1.5f, -2.0f};
  bytes.append(reinterpret_cast<const char*>(&count), 1)
      .append(reinterpret_cast<const char*>(view), 8);
  const double xyz[3] = {0.1, 0.2, 0.3};
  bytes.push_back(static_cast<char>(99));  // alpha
  bytes.append(reinterpret_cast<const char*>(xyz), 24);
  bytes += std::string("\x0b\x16\x21", 3);  // blue 11, green 22, red 33
  const std::string path = (dir / "d.ply").string();
  WriteFileAtomic(path, bytes);
  const PointCloud c = ReadPly(path);
  ASSERT_EQ(c.points.size(), 1u);
  EXPECT_TRUE(SamePoint(c.points[0], {0.1f, 0.2f, 0.3f, 33, 22, 11}));
}

struct BadFile {
  const char* name;
  std::string content;
  const char* expected;  // the message after "<path>"
};

void PrintTo(const BadFile& b, std::ostream* os) {
  *os << b.name;
}

class LocalizeBadPly : public ::testing::TestWithParam<BadFile> {};

TEST_P(LocalizeBadPly, IsAnInputErrorNamingTheLine) {
  const auto dir = ScratchDir(std::string("localize_bad_ply_") + GetParam().name);
  const std::string path = (dir / "bad.ply").string();
  WriteFileAtomic(path, GetParam().content);
  EXPECT_EQ(InputErrorMessage([&] { ReadPly(path); }), path + GetParam().expected);
}

const std::string kHeader =
    "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float "
    "z\n"
    "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
const std::string kBinaryHeader =
    "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float "
    "y\nproperty float z\n"
    "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";

INSTANTIATE_TEST_SUITE_P(
    Files, LocalizeBadPly,
    ::testing::Values(
        BadFile{"not_ply", "PLY\n", ":1: not a PLY file: expected 'ply' on the first line"},
        BadFile{
            "big_endian", "ply\nformat binary_big_endian 1.0\n",
            ":2: binary_big_endian PLY is not supported (expected ascii or binary_little_endian)"},
        BadFile{"no_end_header", "ply\nformat ascii 1.0\nelement vertex 0\n",
                ": the PLY header has no 'end_header' line"},
        BadFile{"no_colour",
                "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float "
                "y\nproperty float z\n"
                "end_header\n1 2 3\n",
                ":3: the vertex element has no 'red' property (expected x y z red green blue)"},
        BadFile{"float_colour",
                "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float "
                "y\nproperty float z\n"
                "property float red\nproperty uchar green\nproperty uchar blue\nend_header\n1 2 3 "
                "0.5 1 1\n",
                ":3: vertex property 'red' must be uchar (0–255)"},
        BadFile{"short_row", kHeader + "1 2 3 4 5 6\n1 2 3 4 5\n",
                ":12: vertex 2: expected 6 values, got 5"},
        BadFile{"colour_out_of_range", kHeader + "1 2 3 4 5 6\n1 2 3 300 5 6\n",
                ":12:4 (red): expected a colour level 0–255, got '300'"},
        BadFile{"not_a_number", kHeader + "1 2 3 4 5 6\n1 two 3 4 5 6\n",
                ":12:2 (y): expected a number, got 'two'"},
        BadFile{"missing_rows", kHeader + "1 2 3 4 5 6\n", ": the file ends after 1 of 2 vertices"},
        BadFile{"truncated_binary", kBinaryHeader + std::string(15 * 2 + 7, '\0'),
                ": the file ends after 2 of 3 vertices (15 bytes each)"},
        BadFile{"count_beyond_the_file",
                "ply\nformat binary_little_endian 1.0\nelement vertex 200000000\nproperty float "
                "x\nproperty float y\n"
                "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar "
                "blue\nend_header\n",
                ":3: 200000000 vertices announced, but only 0 bytes of data follow"}));

TEST(LocalizeIo, PcdRoundTripsKeepTheGridAndItsHoles) {
  const auto dir = ScratchDir("localize_pcd_round_trip");
  const PointCloud c = RandomCloud(2, 20, 15, 0.2);
  for (PcdEncoding e : {PcdEncoding::kAscii, PcdEncoding::kBinary}) {
    const std::string path = (dir / (e == PcdEncoding::kAscii ? "a.pcd" : "b.pcd")).string();
    WriteFileAtomic(path, PcdBytes(c, e));
    const PointCloud back = ReadPcd(path);
    EXPECT_EQ(back.width, 20u);
    EXPECT_EQ(back.height, 15u);
    ASSERT_EQ(back.points.size(), c.points.size());
    for (size_t i = 0; i < c.points.size(); ++i)
      EXPECT_TRUE(SamePoint(back.points[i], c.points[i])) << i;
  }
}

// An LZF stream of literal runs only (valid LZF: control bytes < 32).
std::string LzfLiterals(const std::string& raw) {
  std::string out;
  for (size_t i = 0; i < raw.size(); i += 32) {
    const size_t n = std::min<size_t>(32, raw.size() - i);
    out.push_back(static_cast<char>(n - 1));
    out += raw.substr(i, n);
  }
  return out;
}

TEST(LocalizeIo, PcdAsPclWritesItAsciiWithAFloatRgbAndBinaryCompressed) {
  const auto dir = ScratchDir("localize_pcd_pcl");
  // PCL's PointXYZRGB in ascii: rgb is the packed 0x00RRGGBB read as a float.
  const uint32_t packed = (250u << 16) | (20u << 8) | 10u;
  float as_float;
  std::memcpy(&as_float, &packed, 4);
  char rgb[64];
  std::snprintf(rgb, sizeof rgb, "%.9g", static_cast<double>(as_float));
  const std::string ascii =
      WriteText(dir / "a.pcd",
                std::string("# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
                            "FIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
                            "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n"
                            "0.5 0.25 1 ") +
                    rgb + "\nnan nan nan " + rgb + "\n");
  const PointCloud a = ReadPcd(ascii);
  ASSERT_EQ(a.points.size(), 2u);
  EXPECT_TRUE(SamePoint(a.points[0], {0.5f, 0.25f, 1.0f, 250, 20, 10}));
  EXPECT_TRUE(std::isnan(a.points[1].z));

  // binary_compressed: the fields one after another (all x, all y, all z,
  // all rgb), LZF-compressed, behind the two sizes. One stream of literal
  // runs and one with a back reference (two 0x00 0x00 0x00 0x00 repeats).
  std::string raw;
  const float xs[2] = {1.0f, 2.0f}, ys[2] = {0.0f, 0.0f}, zs[2] = {3.0f, 4.0f};
  const uint32_t colours[2] = {packed, packed};
  raw.append(reinterpret_cast<const char*>(xs), 8).append(reinterpret_cast<const char*>(ys), 8);
  raw.append(reinterpret_cast<const char*>(zs), 8)
      .append(reinterpret_cast<const char*>(colours), 8);
  const std::string header =
      "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH 2\nHEIGHT "
      "1\nPOINTS 2\n"
      "DATA binary_compressed\n";
  // Back reference: 8 literal bytes (xs), then the 8 zero bytes of ys as one
  // literal zero and a 7-byte copy from 1 back (ctrl = (7-2)<<5 | 0, offset byte 0).
  std::string with_ref;
  with_ref.push_back(7);
  with_ref.append(raw.substr(0, 8));
  with_ref.push_back(0);
  with_ref.push_back('\0');
  with_ref.push_back(static_cast<char>((7 - 2) << 5));
  with_ref.push_back(0);
  with_ref += LzfLiterals(raw.substr(16));
  for (const std::string& compressed : {LzfLiterals(raw), with_ref}) {
    std::string bytes = header;
    const uint32_t sizes[2] = {static_cast<uint32_t>(compressed.size()),
                               static_cast<uint32_t>(raw.size())};
    bytes.append(reinterpret_cast<const char*>(sizes), 8).append(compressed);
    const std::string path = (dir / "c.pcd").string();
    WriteFileAtomic(path, bytes);
    const PointCloud c = ReadPcd(path);
    ASSERT_EQ(c.points.size(), 2u);
    EXPECT_TRUE(SamePoint(c.points[0], {1.0f, 0.0f, 3.0f, 250, 20, 10}));
    EXPECT_TRUE(SamePoint(c.points[1], {2.0f, 0.0f, 4.0f, 250, 20, 10}));
  }
  // A corrupt stream: a back reference before any output.
  std::string bytes = header;
  const uint32_t sizes[2] = {2, static_cast<uint32_t>(raw.size())};
  bytes.append(reinterpret_cast<const char*>(sizes), 8).append(std::string("\xa0\x05", 2));
  const std::string path = (dir / "corrupt.pcd").string();
  WriteFileAtomic(path, bytes);
  EXPECT_EQ(InputErrorMessage([&] { ReadPcd(path); }),
            path + ": the compressed data is corrupt (LZF)");
}

TEST(LocalizeIo, BadPcdFilesNameWhatIsWrong) {
  const auto dir = ScratchDir("localize_bad_pcd");
  const std::string head =
      "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n";
  const struct {
    std::string content, expected;
  } cases[] = {
      {"VERSION 0.7\nFIELDS x y z\n", ": not a PCD file: the header has no DATA line"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\nDATA ascii\n1 2 3\n",
       ":2: the PCD needs a colour field rgb or rgba"},
      {head + "WIDTH 3\nHEIGHT 2\nPOINTS 5\nDATA ascii\n",
       ": WIDTH × HEIGHT (3 × 2) must equal POINTS (5)"},
      {head + "WIDTH 2\nHEIGHT 1\nDATA ascii\n1 2 3 4\n1 2\n",
       ":10: point 2: expected 4 values, got 2"},
      {head + "WIDTH 2\nHEIGHT 1\nDATA ascii\n1 2 3 4\n1 2 3 -4\n",
       ":10:4 (rgb): expected a packed colour, got '-4'"},
      {head + "WIDTH 2\nHEIGHT 1\nDATA binary\n" + std::string(20, '\0'),
       ": the file ends after 1 of 2 points (16 bytes each)"},
      {head + "WIDTH 1\nHEIGHT 1\nDATA binary_lzma\n",
       ":8: unknown DATA 'binary_lzma' (expected ascii, binary or binary_compressed)"},
  };
  int k = 0;
  for (const auto& c : cases) {
    const std::string path = (dir / ("bad" + std::to_string(k++) + ".pcd")).string();
    WriteFileAtomic(path, c.content);
    EXPECT_EQ(InputErrorMessage([&] { ReadPcd(path); }), path + c.expected);
  }
}

RgbdFrame SmallFrame() {
  RgbdFrame f;
  f.intrinsics = {8, 6, 5.0, 5.5, 3.5, 2.5};
  f.depth_scale_m = 0.001;
  Random rng(5);
  for (int i = 0; i < 48; ++i) {
    f.depth.push_back(i % 7 == 0 ? 0 : static_cast<uint16_t>(300 + rng.Below(60000)));
    for (int c = 0; c < 3; ++c) f.rgb.push_back(static_cast<uint8_t>(rng.Below(256)));
  }
  return f;
}

TEST(LocalizeIo, RgbdPairsRoundTripAndDeprojectAsTheSdkDoes) {
  const auto dir = ScratchDir("localize_rgbd_round_trip");
  const RgbdFrame f = SmallFrame();
  const std::string yaml = WriteRgbd(f, dir.string(), "cam");
  const CameraData read = ReadCamera(yaml);
  const RgbdFrame& back = std::get<RgbdFrame>(read.data);
  EXPECT_EQ(back.depth, f.depth);
  EXPECT_EQ(back.rgb, f.rgb);
  EXPECT_EQ(back.intrinsics.fy, 5.5);
  EXPECT_EQ(back.intrinsics.ppx, 3.5);
  // Pixel (u, v) = (5, 1) at depth d: z = d · scale, x = z (u − ppx)/fx, y = z (v − ppy)/fy.
  const PointCloud cloud = FrameToCloud(back);
  const size_t i = 1 * 8 + 5;
  const float z = static_cast<float>(f.depth[i]) * 0.001f;
  EXPECT_FLOAT_EQ(cloud.points[i].z, z);
  EXPECT_FLOAT_EQ(cloud.points[i].x, z * (5 - 3.5f) / 5.0f);
  EXPECT_FLOAT_EQ(cloud.points[i].y, z * (1 - 2.5f) / 5.5f);
  EXPECT_TRUE(std::isnan(cloud.points[0].x));  // depth 0: no measurement
  EXPECT_EQ(cloud.points[i].r, f.rgb[3 * i]);
}

TEST(LocalizeIo, BadRgbdFilesNameTheFileAndWhatWasExpected) {
  const auto dir = ScratchDir("localize_bad_rgbd");
  const RgbdFrame f = SmallFrame();
  const std::string yaml = WriteRgbd(f, dir.string(), "cam");
  const std::string color = (dir / "cam_color.png").string(),
                    depth = (dir / "cam_depth.png").string();
  const std::string base =
      "width: 8\nheight: 6\nfx: 5\nfy: 5.5\nppx: 3.5\nppy: 2.5\ndepth_scale_m: 0.001\n";
  const struct {
    std::string yaml, expected_file, expected;
  } cases[] = {
      {"color: cam_depth.png\ndepth: cam_color.png\n" + base, depth,
       ": expected an 8-bit RGB colour image, got 16-bit gray (is this the depth image?)"},
      {"color: cam_color.png\ndepth: cam_depth.png\nwidth: 9\nheight: 6\nfx: 5\nfy: 5\nppx: "
       "3\nppy: 2\n"
       "depth_scale_m: 0.001\n",
       color,
       ": the image is 8×6, but " + (dir / "b1.yaml").string() +
           " says 9×6 (colour and depth must be aligned)"},
      {"color: cam_color.png\ndepth: cam_depth.png\n" + base + "coeffs: [0.1, 0, 0, 0, 0]\n",
       (dir / "b2.yaml").string(),
       ":10 (coeffs): non-zero distortion coefficients: distortion is not modelled (expected an "
       "undistorted, aligned stream with coeffs all 0)"},
      {"color: cam_color.png\ndepth: cam_depth.png\nwidth: 8\nheight: 6\nfx: -5\nfy: 5\nppx: "
       "3\nppy: 2\n"
       "depth_scale_m: 0.001\n",
       (dir / "b3.yaml").string(), ": focal lengths fx and fy must be positive numbers of pixels"},
      {"color: missing.png\ndepth: cam_depth.png\n" + base, (dir / "missing.png").string(), ""},
  };
  int k = 0;
  for (const auto& c : cases) {
    const std::string path = (dir / ("b" + std::to_string(k++) + ".yaml")).string();
    WriteText(path, c.yaml);
    const std::string message = InputErrorMessage([&] { ReadRgbd(path); });
    EXPECT_EQ(message.rfind(c.expected_file, 0), 0u) << message;
    if (!c.expected.empty()) {
      EXPECT_EQ(message, c.expected_file + c.expected);
    }
  }
  WriteText(dir / "junk.png", "not a png at all");
  WriteText(dir / "b9.yaml", "color: junk.png\ndepth: cam_depth.png\n" + base);
  EXPECT_EQ(InputErrorMessage([&] { ReadRgbd((dir / "b9.yaml").string()); }),
            (dir / "junk.png").string() + ": not a PNG file");
  EXPECT_EQ(InputErrorMessage([&] { ReadCamera((dir / "x.las").string()); }),
            (dir / "x.las").string() +
                ": unknown camera file type '.las' (expected .ply, .pcd, or .yaml naming a colour "
                "and a depth PNG)");
}

}  // namespace
}  // namespace stemcut::localize
