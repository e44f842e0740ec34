#include "stemcut/localize/cloud_io.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string_view>

#include "png_io.h"
#include "stemcut/core/atomic_file.h"
#include "stemcut/core/error.h"
#include "stemcut/core/number.h"
#include "stemcut/core/yaml_input.h"

namespace stemcut::localize {
namespace {

namespace fs = std::filesystem;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr size_t kMaxPoints = size_t{1} << 28;  // 268M points: far beyond any camera

SourceLocation AtLine(const std::string& path, int line) {
  return SourceLocation{path, line, 0, ""};
}

// The text's lines with their 1-based numbers; '\r' before '\n' dropped.
class LineReader {
 public:
  explicit LineReader(std::string_view text, size_t offset = 0, int line = 0)
      : text_(text), pos_(offset), line_(line) {}

  bool Next(std::string_view* out) {
    if (pos_ >= text_.size()) return false;
    size_t end = text_.find('\n', pos_);
    const bool terminated = end != std::string_view::npos;
    if (!terminated) end = text_.size();
    std::string_view l = text_.substr(pos_, end - pos_);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    pos_ = terminated ? end + 1 : end;
    ++line_;
    *out = l;
    return true;
  }
  int line() const { return line_; }
  size_t position() const { return pos_; }

 private:
  std::string_view text_;
  size_t pos_;
  int line_;
};

std::vector<std::string_view> Tokens(std::string_view line) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

bool ParseDouble(std::string_view s, double* out) {
  // from_chars does not take a leading '+'; the formats never write one.
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
  if (ec == std::errc() && ptr == s.data() + s.size()) return true;
  // "nan"/"inf" in any case, as some writers print them.
  std::string lower(s);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == "nan" || lower == "-nan")
    *out = std::numeric_limits<double>::quiet_NaN();
  else if (lower == "inf" || lower == "+inf")
    *out = INFINITY;
  else if (lower == "-inf")
    *out = -INFINITY;
  else
    return false;
  return true;
}

bool ParseInteger(std::string_view s, long long* out) {
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
  return ec == std::errc() && ptr == s.data() + s.size();
}

bool ParseCountToken(std::string_view s, size_t* out) {
  long long v = 0;
  if (!ParseInteger(s, &v) || v < 0) return false;
  *out = static_cast<size_t>(v);
  return true;
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// ---------------------------------------------------------------- PLY

enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

bool PlyTypeFromName(std::string_view name, PlyType* t) {
  static const std::pair<std::string_view, PlyType> kNames[] = {
      {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},       {"uchar", PlyType::kUint8},
      {"uint8", PlyType::kUint8},    {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16},  {"uint16", PlyType::kUint16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},    {"uint", PlyType::kUint32},     {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const auto& [n, type] : kNames) {
    if (n == name) {
      *t = type;
      return true;
    }
  }
  return false;
}

size_t PlySize(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 0;
}

bool IsFloat(PlyType t) {
  return t == PlyType::kFloat32 || t == PlyType::kFloat64;
}

// A little-endian value of type t at p, as a double.
double LoadLe(const char* p, PlyType t) {
  switch (t) {
    case PlyType::kInt8: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case PlyType::kUint8: {
      uint8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case PlyType::kInt16: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case PlyType::kUint16: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case PlyType::kInt32: {
      int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case PlyType::kUint32: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case PlyType::kFloat32: {
      float v;
      std::memcpy(&v, p, 4);
      return static_cast<double>(v);
    }
    case PlyType::kFloat64: {
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
  }
  return 0.0;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;
  bool list = false;
  PlyType count_type = PlyType::kUint8;
};

struct PlyElement {
  std::string name;
  size_t count = 0;
  int line = 0;
  std::vector<PlyProperty> properties;
};

// Bytes of one binary item of `e` at `p` (lists read their counts); 0 when it runs past `end`.
size_t BinaryItemSize(const PlyElement& e, const char* p, const char* end) {
  size_t size = 0;
  for (const PlyProperty& prop : e.properties) {
    if (!prop.list) {
      size += PlySize(prop.type);
      continue;
    }
    const size_t n_size = PlySize(prop.count_type);
    if (p + size + n_size > end) return 0;
    const double n = LoadLe(p + size, prop.count_type);
    if (n < 0) return 0;
    size += n_size + static_cast<size_t>(n) * PlySize(prop.type);
  }
  return p + size > end ? 0 : size;
}

}  // namespace

PointCloud ReadPly(const std::string& path) {
  const std::string bytes = ReadFile(path);
  LineReader lines(bytes);
  std::string_view line;
  if (!lines.Next(&line) || line != "ply") {
    throw InputError(AtLine(path, 1), "not a PLY file: expected 'ply' on the first line");
  }
  bool binary = false, have_format = false, have_end = false;
  std::vector<PlyElement> elements;
  while (lines.Next(&line)) {
    const auto tok = Tokens(line);
    if (tok.empty()) continue;
    const int n = lines.line();
    if (tok[0] == "comment" || tok[0] == "obj_info") continue;
    if (tok[0] == "end_header") {
      have_end = true;
      break;
    }
    if (tok[0] == "format") {
      if (tok.size() != 3 || tok[2] != "1.0")
        throw InputError(AtLine(path, n), "expected 'format <encoding> 1.0'");
      if (tok[1] == "ascii")
        binary = false;
      else if (tok[1] == "binary_little_endian")
        binary = true;
      else if (tok[1] == "binary_big_endian") {
        throw InputError(
            AtLine(path, n),
            "binary_big_endian PLY is not supported (expected ascii or binary_little_endian)");
      } else {
        throw InputError(AtLine(path, n), "unknown PLY format '" + std::string(tok[1]) + "'");
      }
      have_format = true;
    } else if (tok[0] == "element") {
      PlyElement e;
      if (tok.size() != 3 || !ParseCountToken(tok[2], &e.count)) {
        throw InputError(AtLine(path, n), "expected 'element <name> <count>'");
      }
      if (e.count > kMaxPoints)
        throw InputError(AtLine(path, n), fmt::format("{} items is too many", e.count));
      e.name = tok[1];
      e.line = n;
      elements.push_back(std::move(e));
    } else if (tok[0] == "property") {
      if (elements.empty()) throw InputError(AtLine(path, n), "a property before any element");
      PlyProperty prop;
      bool ok = false;
      if (tok.size() == 5 && tok[1] == "list") {
        prop.list = true;
        prop.name = tok[4];
        ok = PlyTypeFromName(tok[2], &prop.count_type) && !IsFloat(prop.count_type) &&
             PlyTypeFromName(tok[3], &prop.type);
      } else if (tok.size() == 3) {
        prop.name = tok[2];
        ok = PlyTypeFromName(tok[1], &prop.type);
      }
      if (!ok) {
        throw InputError(
            AtLine(path, n),
            "expected 'property <type> <name>' or 'property list <count type> <type> <name>' with "
            "PLY types (char, uchar, short, ushort, int, uint, float, double)");
      }
      elements.back().properties.push_back(prop);
    } else {
      throw InputError(AtLine(path, n), "unexpected header line '" + std::string(line) + "'");
    }
  }
  if (!have_format) throw InputError(InFile(path), "the PLY header has no 'format' line");
  if (!have_end) throw InputError(InFile(path), "the PLY header has no 'end_header' line");
  const int header_lines = lines.line();
  const size_t data_start = lines.position();

  size_t vertex_index = elements.size();
  for (size_t i = 0; i < elements.size(); ++i) {
    if (elements[i].name == "vertex") vertex_index = i;
  }
  if (vertex_index == elements.size())
    throw InputError(InFile(path), "the PLY file has no 'vertex' element");
  const PlyElement& vertex = elements[vertex_index];
  // Where each needed property sits in a vertex.
  const char* kNeeded[6] = {"x", "y", "z", "red", "green", "blue"};
  int where[6] = {-1, -1, -1, -1, -1, -1};
  size_t offset[6] = {}, stride = 0;
  for (size_t k = 0; k < vertex.properties.size(); ++k) {
    const PlyProperty& prop = vertex.properties[k];
    if (prop.list)
      throw InputError(AtLine(path, vertex.line), "a list property in 'vertex' is not supported");
    for (int q = 0; q < 6; ++q) {
      if (prop.name == kNeeded[q]) {
        where[q] = static_cast<int>(k);
        offset[q] = stride;
        const bool coordinate = q < 3;
        if (coordinate && !IsFloat(prop.type)) {
          throw InputError(AtLine(path, vertex.line),
                           "vertex property '" + prop.name + "' must be float or double");
        }
        if (!coordinate && prop.type != PlyType::kUint8) {
          throw InputError(AtLine(path, vertex.line),
                           "vertex property '" + prop.name + "' must be uchar (0–255)");
        }
      }
    }
    stride += PlySize(prop.type);
  }
  for (int q = 0; q < 6; ++q) {
    if (where[q] < 0) {
      throw InputError(AtLine(path, vertex.line), std::string("the vertex element has no '") +
                                                      kNeeded[q] +
                                                      "' property (expected x y z red green blue)");
    }
  }

  // Every vertex takes at least one byte: a count beyond the file is a lie, found before allocating.
  if (vertex.count > bytes.size() - data_start) {
    throw InputError(AtLine(path, vertex.line),
                     fmt::format("{} vertices announced, but only {} bytes of data follow",
                                 vertex.count, bytes.size() - data_start));
  }
  PointCloud cloud;
  cloud.source = path;
  cloud.width = static_cast<uint32_t>(vertex.count);
  cloud.height = 1;
  cloud.points.resize(vertex.count);
  if (binary) {
    const char* p = bytes.data() + data_start;
    const char* end = bytes.data() + bytes.size();
    for (size_t e = 0; e < vertex_index; ++e) {
      for (size_t i = 0; i < elements[e].count; ++i) {
        const size_t size = BinaryItemSize(elements[e], p, end);
        if (size == 0 && !elements[e].properties.empty()) {
          throw InputError(InFile(path),
                           fmt::format("the file ends inside element '{}' (item {} of {})",
                                       elements[e].name, i + 1, elements[e].count));
        }
        p += size;
      }
    }
    const size_t available = static_cast<size_t>(end - p);
    if (stride > 0 && available / stride < vertex.count) {
      throw InputError(InFile(path),
                       fmt::format("the file ends after {} of {} vertices ({} bytes each)",
                                   available / stride, vertex.count, stride));
    }
    const PlyType tx = vertex.properties[where[0]].type;
    for (size_t i = 0; i < vertex.count; ++i, p += stride) {
      ColorPoint& pt = cloud.points[i];
      pt.x = static_cast<float>(LoadLe(p + offset[0], tx));
      pt.y = static_cast<float>(LoadLe(p + offset[1], vertex.properties[where[1]].type));
      pt.z = static_cast<float>(LoadLe(p + offset[2], vertex.properties[where[2]].type));
      pt.r = static_cast<uint8_t>(p[offset[3]]);
      pt.g = static_cast<uint8_t>(p[offset[4]]);
      pt.b = static_cast<uint8_t>(p[offset[5]]);
    }
    return cloud;
  }
  LineReader data(bytes, data_start, header_lines);
  for (size_t e = 0; e < vertex_index; ++e) {
    for (size_t i = 0; i < elements[e].count; ++i) {
      if (!data.Next(&line)) {
        throw InputError(InFile(path),
                         fmt::format("the file ends inside element '{}' (item {} of {})",
                                     elements[e].name, i + 1, elements[e].count));
      }
    }
  }
  const size_t want = vertex.properties.size();
  for (size_t i = 0; i < vertex.count; ++i) {
    if (!data.Next(&line)) {
      throw InputError(InFile(path),
                       fmt::format("the file ends after {} of {} vertices", i, vertex.count));
    }
    const auto tok = Tokens(line);
    if (tok.size() != want) {
      throw InputError(
          AtLine(path, data.line()),
          fmt::format("vertex {}: expected {} values, got {}", i + 1, want, tok.size()));
    }
    double v[6];
    for (int q = 0; q < 6; ++q) {
      const std::string_view t = tok[static_cast<size_t>(where[q])];
      if (q < 3) {
        if (!ParseDouble(t, &v[q])) {
          throw InputError(SourceLocation{path, data.line(), where[q] + 1, kNeeded[q]},
                           "expected a number, got '" + std::string(t) + "'");
        }
      } else {
        long long c = 0;
        if (!ParseInteger(t, &c) || c < 0 || c > 255) {
          throw InputError(SourceLocation{path, data.line(), where[q] + 1, kNeeded[q]},
                           "expected a colour level 0–255, got '" + std::string(t) + "'");
        }
        v[q] = static_cast<double>(c);
      }
    }
    ColorPoint& pt = cloud.points[i];
    pt.x = static_cast<float>(v[0]), pt.y = static_cast<float>(v[1]),
    pt.z = static_cast<float>(v[2]);
    pt.r = static_cast<uint8_t>(v[3]), pt.g = static_cast<uint8_t>(v[4]),
    pt.b = static_cast<uint8_t>(v[5]);
  }
  return cloud;
}

std::string PlyBytes(const PointCloud& cloud, PlyEncoding encoding) {
  size_t n = 0;
  for (const ColorPoint& p : cloud.points)
    n += std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
  std::string out = fmt::format(
      "ply\nformat {} 1.0\ncomment stemcut\nelement vertex {}\nproperty float x\nproperty float "
      "y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n",
      encoding == PlyEncoding::kAscii ? "ascii" : "binary_little_endian", n);
  if (encoding == PlyEncoding::kBinaryLittleEndian) {
    const size_t header = out.size();
    out.resize(header + n * 15);
    char* w = out.data() + header;
    for (const ColorPoint& p : cloud.points) {
      if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) continue;
      std::memcpy(w, &p.x, 4), std::memcpy(w + 4, &p.y, 4), std::memcpy(w + 8, &p.z, 4);
      w[12] = static_cast<char>(p.r), w[13] = static_cast<char>(p.g),
      w[14] = static_cast<char>(p.b);
      w += 15;
    }
    return out;
  }
  for (const ColorPoint& p : cloud.points) {
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) continue;
    out += fmt::format("{} {} {} {} {} {}\n", p.x, p.y, p.z, p.r, p.g, p.b);
  }
  return out;
}

// ---------------------------------------------------------------- PCD

namespace {

struct PcdField {
  std::string name;
  size_t size = 4;
  char type = 'F';
  size_t count = 1;
  size_t offset = 0;  // in a binary point
};

// LZF (liblzf) decompression, as PCL's binary_compressed uses it.
bool LzfDecompress(const uint8_t* in, size_t in_size, uint8_t* out, size_t out_size) {
  size_t ip = 0, op = 0;
  while (ip < in_size) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {
      const size_t len = ctrl + 1;
      if (ip + len > in_size || op + len > out_size) return false;
      std::memcpy(out + op, in + ip, len);
      ip += len, op += len;
    } else {
      size_t len = ctrl >> 5;
      if (len == 7) {
        if (ip >= in_size) return false;
        len += in[ip++];
      }
      if (ip >= in_size) return false;
      const size_t back = ((ctrl & 0x1f) << 8) + in[ip++] + 1;
      len += 2;
      if (back > op || op + len > out_size) return false;
      for (size_t k = 0; k < len; ++k, ++op) out[op] = out[op - back];
    }
  }
  return op == out_size;
}

double LoadPcd(const uint8_t* p, const PcdField& f) {
  if (f.type == 'F') {
    if (f.size == 4) {
      float v;
      std::memcpy(&v, p, 4);
      return static_cast<double>(v);
    }
    double v;
    std::memcpy(&v, p, 8);
    return v;
  }
  if (f.type == 'U') {
    if (f.size == 1) return p[0];
    if (f.size == 2) {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    if (f.size == 4) {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    uint64_t v;
    std::memcpy(&v, p, 8);
    return static_cast<double>(v);
  }
  if (f.size == 1) {
    int8_t v;
    std::memcpy(&v, p, 1);
    return v;
  }
  if (f.size == 2) {
    int16_t v;
    std::memcpy(&v, p, 2);
    return v;
  }
  if (f.size == 4) {
    int32_t v;
    std::memcpy(&v, p, 4);
    return v;
  }
  int64_t v;
  std::memcpy(&v, p, 8);
  return static_cast<double>(v);
}

void SetColour(uint32_t packed, ColorPoint* p) {
  p->r = static_cast<uint8_t>((packed >> 16) & 0xff);
  p->g = static_cast<uint8_t>((packed >> 8) & 0xff);
  p->b = static_cast<uint8_t>(packed & 0xff);
}

}  // namespace

PointCloud ReadPcd(const std::string& path) {
  const std::string bytes = ReadFile(path);
  LineReader lines(bytes);
  std::string_view line;
  std::vector<PcdField> fields;
  std::vector<std::string_view> sizes, types, counts;
  int fields_line = 0;
  size_t width = 0, height = 0, points = 0;
  bool have_width = false, have_height = false, have_points = false;
  std::string data_kind;
  while (lines.Next(&line)) {
    const auto tok = Tokens(line);
    const int n = lines.line();
    if (tok.empty() || tok[0][0] == '#') continue;
    const std::string key(tok[0]);
    if (key == "VERSION") continue;
    if (key == "FIELDS") {
      for (size_t i = 1; i < tok.size(); ++i) fields.push_back({std::string(tok[i])});
      fields_line = n;
    } else if (key == "SIZE") {
      sizes.assign(tok.begin() + 1, tok.end());
    } else if (key == "TYPE") {
      types.assign(tok.begin() + 1, tok.end());
    } else if (key == "COUNT") {
      counts.assign(tok.begin() + 1, tok.end());
    } else if (key == "WIDTH") {
      have_width = tok.size() == 2 && ParseCountToken(tok[1], &width);
      if (!have_width) throw InputError(AtLine(path, n), "expected 'WIDTH <count>'");
    } else if (key == "HEIGHT") {
      have_height = tok.size() == 2 && ParseCountToken(tok[1], &height);
      if (!have_height) throw InputError(AtLine(path, n), "expected 'HEIGHT <count>'");
    } else if (key == "VIEWPOINT") {
      continue;
    } else if (key == "POINTS") {
      have_points = tok.size() == 2 && ParseCountToken(tok[1], &points);
      if (!have_points) throw InputError(AtLine(path, n), "expected 'POINTS <count>'");
    } else if (key == "DATA") {
      if (tok.size() != 2)
        throw InputError(AtLine(path, n), "expected 'DATA ascii|binary|binary_compressed'");
      data_kind = tok[1];
      if (data_kind != "ascii" && data_kind != "binary" && data_kind != "binary_compressed") {
        throw InputError(AtLine(path, n), "unknown DATA '" + data_kind +
                                              "' (expected ascii, binary or binary_compressed)");
      }
      break;
    } else {
      throw InputError(AtLine(path, n), "unexpected PCD header line '" + std::string(line) + "'");
    }
  }
  if (data_kind.empty())
    throw InputError(InFile(path), "not a PCD file: the header has no DATA line");
  const int header_line = lines.line();
  if (fields.empty()) throw InputError(InFile(path), "the PCD header has no FIELDS line");
  if (sizes.size() != fields.size() || types.size() != fields.size() ||
      (!counts.empty() && counts.size() != fields.size())) {
    throw InputError(AtLine(path, fields_line),
                     "FIELDS, SIZE, TYPE and COUNT must have one entry per field");
  }
  size_t point_size = 0, values = 0;
  for (size_t i = 0; i < fields.size(); ++i) {
    PcdField& f = fields[i];
    if (!ParseCountToken(sizes[i], &f.size) ||
        (f.size != 1 && f.size != 2 && f.size != 4 && f.size != 8)) {
      throw InputError(AtLine(path, fields_line),
                       "field '" + f.name + "': SIZE must be 1, 2, 4 or 8");
    }
    if (types[i].size() != 1 ||
        std::string_view("FUI").find(types[i][0]) == std::string_view::npos ||
        (types[i][0] == 'F' && f.size < 4)) {
      throw InputError(AtLine(path, fields_line),
                       "field '" + f.name + "': TYPE must be F (4 or 8), U or I");
    }
    f.type = types[i][0];
    if (!counts.empty() && (!ParseCountToken(counts[i], &f.count) || f.count == 0)) {
      throw InputError(AtLine(path, fields_line), "field '" + f.name + "': COUNT must be ≥ 1");
    }
    f.offset = point_size;
    point_size += f.size * f.count;
    values += f.count;
  }
  if (!have_width || !have_height)
    throw InputError(InFile(path), "the PCD header needs WIDTH and HEIGHT");
  if (!have_points) points = width * height;
  if (width * height != points || points > kMaxPoints || width > kMaxPoints ||
      height > kMaxPoints) {
    throw InputError(InFile(path), fmt::format("WIDTH × HEIGHT ({} × {}) must equal POINTS ({})",
                                               width, height, points));
  }
  int fx = -1, fy = -1, fz = -1, frgb = -1;
  for (size_t i = 0; i < fields.size(); ++i) {
    const std::string& name = fields[i].name;
    const int k = static_cast<int>(i);
    if (name == "x")
      fx = k;
    else if (name == "y")
      fy = k;
    else if (name == "z")
      fz = k;
    else if (name == "rgb" || name == "rgba")
      frgb = k;
  }
  if (fx < 0 || fy < 0 || fz < 0)
    throw InputError(AtLine(path, fields_line), "the PCD needs fields x, y and z");
  if (frgb < 0)
    throw InputError(AtLine(path, fields_line), "the PCD needs a colour field rgb or rgba");
  for (int k : {fx, fy, fz}) {
    if (fields[k].type != 'F' || fields[k].count != 1) {
      throw InputError(AtLine(path, fields_line),
                       "field '" + fields[k].name + "' must be TYPE F with COUNT 1");
    }
  }
  if (fields[frgb].size != 4 || fields[frgb].type == 'I' || fields[frgb].count != 1) {
    throw InputError(AtLine(path, fields_line),
                     "field '" + fields[frgb].name + "' must be SIZE 4, TYPE F or U, COUNT 1");
  }

  const size_t data_start = lines.position();
  const size_t data_bytes = bytes.size() - data_start;
  if (data_kind != "binary_compressed" && points > data_bytes) {
    throw InputError(
        InFile(path),
        fmt::format("{} points announced, but only {} bytes of data follow", points, data_bytes));
  }
  PointCloud cloud;
  cloud.source = path;
  cloud.width = static_cast<uint32_t>(width);
  cloud.height = static_cast<uint32_t>(height);
  if (data_kind == "binary_compressed")
    cloud.points.reserve(0);
  else
    cloud.points.resize(points);
  auto from_binary = [&](const uint8_t* point, ColorPoint* out) {
    out->x = static_cast<float>(LoadPcd(point + fields[fx].offset, fields[fx]));
    out->y = static_cast<float>(LoadPcd(point + fields[fy].offset, fields[fy]));
    out->z = static_cast<float>(LoadPcd(point + fields[fz].offset, fields[fz]));
    uint32_t packed;
    std::memcpy(&packed, point + fields[frgb].offset, 4);
    SetColour(packed, out);
  };
  if (data_kind == "binary") {
    const size_t available = bytes.size() - data_start;
    if (point_size > 0 && available / point_size < points) {
      throw InputError(InFile(path),
                       fmt::format("the file ends after {} of {} points ({} bytes each)",
                                   available / point_size, points, point_size));
    }
    const auto* p = reinterpret_cast<const uint8_t*>(bytes.data() + data_start);
    for (size_t i = 0; i < points; ++i) from_binary(p + i * point_size, &cloud.points[i]);
    return cloud;
  }
  if (data_kind == "binary_compressed") {
    if (bytes.size() - data_start < 8)
      throw InputError(InFile(path), "the compressed data has no size header");
    uint32_t compressed = 0, uncompressed = 0;
    std::memcpy(&compressed, bytes.data() + data_start, 4);
    std::memcpy(&uncompressed, bytes.data() + data_start + 4, 4);
    if (uncompressed != points * point_size) {
      throw InputError(
          InFile(path),
          fmt::format("the compressed data holds {} bytes, expected {} ({} points of {} bytes)",
                      uncompressed, points * point_size, points, point_size));
    }
    if (compressed > bytes.size() - data_start - 8)
      throw InputError(InFile(path), "the compressed data is truncated");
    // LZF expands at most about 132-fold (a 264-byte match in 2 bytes).
    if (uncompressed > 132.0 * compressed + 64.0)
      throw InputError(InFile(path), "the compressed data is corrupt (size)");
    cloud.points.resize(points);
    std::vector<uint8_t> raw(uncompressed);
    if (!LzfDecompress(reinterpret_cast<const uint8_t*>(bytes.data() + data_start + 8), compressed,
                       raw.data(), raw.size())) {
      throw InputError(InFile(path), "the compressed data is corrupt (LZF)");
    }
    // Field-major: every point's first field, then every point's second, ...
    std::vector<size_t> field_start(fields.size());
    size_t at = 0;
    for (size_t k = 0; k < fields.size(); ++k) {
      field_start[k] = at;
      at += points * fields[k].size * fields[k].count;
    }
    auto value = [&](int k, size_t i) {
      return raw.data() + field_start[static_cast<size_t>(k)] + i * fields[k].size;
    };
    for (size_t i = 0; i < points; ++i) {
      ColorPoint& out = cloud.points[i];
      out.x = static_cast<float>(LoadPcd(value(fx, i), fields[fx]));
      out.y = static_cast<float>(LoadPcd(value(fy, i), fields[fy]));
      out.z = static_cast<float>(LoadPcd(value(fz, i), fields[fz]));
      uint32_t packed;
      std::memcpy(&packed, value(frgb, i), 4);
      SetColour(packed, &out);
    }
    return cloud;
  }
  // ascii: one point per line, COUNT values per field.
  LineReader data(bytes, data_start, header_line);
  std::vector<size_t> first_value(fields.size());
  size_t v = 0;
  for (size_t k = 0; k < fields.size(); ++k) first_value[k] = v, v += fields[k].count;
  for (size_t i = 0; i < points; ++i) {
    do {
      if (!data.Next(&line)) {
        throw InputError(InFile(path),
                         fmt::format("the file ends after {} of {} points", i, points));
      }
    } while (Tokens(line).empty());
    const auto tok = Tokens(line);
    if (tok.size() != values) {
      throw InputError(
          AtLine(path, data.line()),
          fmt::format("point {}: expected {} values, got {}", i + 1, values, tok.size()));
    }
    double xyz[3];
    const int which[3] = {fx, fy, fz};
    for (int a = 0; a < 3; ++a) {
      const size_t col = first_value[static_cast<size_t>(which[a])];
      if (!ParseDouble(tok[col], &xyz[a])) {
        throw InputError(
            SourceLocation{path, data.line(), static_cast<int>(col) + 1, fields[which[a]].name},
            "expected a number, got '" + std::string(tok[col]) + "'");
      }
    }
    ColorPoint& out = cloud.points[i];
    out.x = static_cast<float>(xyz[0]), out.y = static_cast<float>(xyz[1]),
    out.z = static_cast<float>(xyz[2]);
    const size_t col = first_value[static_cast<size_t>(frgb)];
    uint32_t packed = 0;
    bool ok = false;
    if (fields[frgb].type == 'U') {
      long long u = 0;
      ok = ParseInteger(tok[col], &u) && u >= 0 && u <= 0xffffffffLL;
      packed = static_cast<uint32_t>(u);
    } else {
      double f = 0.0;
      ok = ParseDouble(tok[col], &f);
      const float ff = static_cast<float>(f);
      std::memcpy(&packed, &ff, 4);
    }
    if (!ok) {
      throw InputError(
          SourceLocation{path, data.line(), static_cast<int>(col) + 1, fields[frgb].name},
          "expected a packed colour, got '" + std::string(tok[col]) + "'");
    }
    SetColour(packed, &out);
  }
  return cloud;
}

std::string PcdBytes(const PointCloud& cloud, PcdEncoding encoding) {
  const bool ascii = encoding == PcdEncoding::kAscii;
  // Binary writes rgb as PCL does (the packed bits in a float); ascii as an integer.
  std::string out = fmt::format(
      "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 "
      "4\nTYPE F F F {}\n"
      "COUNT 1 1 1 1\nWIDTH {}\nHEIGHT {}\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {}\nDATA {}\n",
      ascii ? "U" : "F", cloud.width, cloud.height, cloud.points.size(),
      ascii ? "ascii" : "binary");
  if (!ascii) {
    const size_t header = out.size();
    out.resize(header + cloud.points.size() * 16);
    char* w = out.data() + header;
    for (const ColorPoint& p : cloud.points) {
      const uint32_t packed = (uint32_t{p.r} << 16) | (uint32_t{p.g} << 8) | p.b;
      std::memcpy(w, &p.x, 4), std::memcpy(w + 4, &p.y, 4), std::memcpy(w + 8, &p.z, 4),
          std::memcpy(w + 12, &packed, 4);
      w += 16;
    }
    return out;
  }
  for (const ColorPoint& p : cloud.points) {
    const uint32_t packed = (uint32_t{p.r} << 16) | (uint32_t{p.g} << 8) | p.b;
    if (std::isfinite(p.x))
      out += fmt::format("{} {} {} {}\n", p.x, p.y, p.z, packed);
    else
      out += fmt::format("nan nan nan {}\n", packed);
  }
  return out;
}

// ---------------------------------------------------------------- RGB-D

namespace {

double CameraNumber(const std::string& path, const YAML::Node& root, const char* key) {
  if (!root[key]) throw InputError(InFile(path), std::string("missing '") + key + "'");
  const double v = YamlAs<double>(path, root[key], key, "a number");
  if (!std::isfinite(v))
    throw InputError(YamlWhere(path, root[key], key),
                     std::string("expected a finite '") + key + "'");
  return v;
}

}  // namespace

RgbdFrame ReadRgbd(const std::string& camera_yaml) {
  const std::string& path = camera_yaml;
  const YAML::Node root = LoadYamlMap(path);
  CheckYamlKeys(path, root, "",
                {"color", "depth", "width", "height", "fx", "fy", "ppx", "ppy", "depth_scale_m",
                 "model", "coeffs"});
  RgbdFrame frame;
  frame.source = path;
  for (const char* key : {"color", "depth"}) {
    if (!root[key])
      throw InputError(InFile(path),
                       std::string("missing '") + key + "' (the PNG file, relative to this file)");
  }
  const fs::path dir = fs::path(path).parent_path();
  const std::string color =
      (dir / YamlAs<std::string>(path, root["color"], "color", "a path")).string();
  const std::string depth =
      (dir / YamlAs<std::string>(path, root["depth"], "depth", "a path")).string();
  Intrinsics& in = frame.intrinsics;
  for (const char* key : {"width", "height"}) {
    if (!root[key]) throw InputError(InFile(path), std::string("missing '") + key + "'");
  }
  in.width = YamlAs<int>(path, root["width"], "width", "a pixel count");
  in.height = YamlAs<int>(path, root["height"], "height", "a pixel count");
  in.fx = CameraNumber(path, root, "fx");
  in.fy = CameraNumber(path, root, "fy");
  in.ppx = CameraNumber(path, root, "ppx");
  in.ppy = CameraNumber(path, root, "ppy");
  std::string error;
  if (!in.Validate(&error)) throw InputError(InFile(path), error);
  frame.depth_scale_m = CameraNumber(path, root, "depth_scale_m");
  if (!(frame.depth_scale_m > 0.0 && frame.depth_scale_m <= 0.01)) {
    throw InputError(
        YamlWhere(path, root["depth_scale_m"], "depth_scale_m"),
        "expected depth_scale_m in (0, 0.01] metres per depth unit (the D415 uses 0.001)");
  }
  if (root["coeffs"]) {
    const auto coeffs =
        YamlAs<std::vector<double>>(path, root["coeffs"], "coeffs", "a list of numbers");
    for (double c : coeffs) {
      if (c != 0.0) {
        throw InputError(YamlWhere(path, root["coeffs"], "coeffs"),
                         "non-zero distortion coefficients: distortion is not modelled (expected "
                         "an undistorted, aligned stream with coeffs all 0)");
      }
    }
  }
  const png::Image c = png::Decode(ReadFile(color), color);
  const png::Image d = png::Decode(ReadFile(depth), depth);
  if (c.channels != 3 || c.bit_depth != 8) {
    throw InputError(
        InFile(color),
        "expected an 8-bit RGB colour image, got 16-bit gray (is this the depth image?)");
  }
  if (d.channels != 1 || d.bit_depth != 16) {
    throw InputError(
        InFile(depth),
        "expected a 16-bit gray depth image, got 8-bit RGB (is this the colour image?)");
  }
  for (const auto& [img, file] : {std::pair{&c, color}, std::pair{&d, depth}}) {
    if (img->width != in.width || img->height != in.height) {
      throw InputError(
          InFile(file),
          fmt::format("the image is {}×{}, but {} says {}×{} (colour and depth must be aligned)",
                      img->width, img->height, path, in.width, in.height));
    }
  }
  frame.rgb = c.rgb;
  frame.depth = d.gray16;
  return frame;
}

std::string WriteRgbd(const RgbdFrame& frame, const std::string& dir, const std::string& stem) {
  const Intrinsics& in = frame.intrinsics;
  const std::string color = stem + "_color.png", depth = stem + "_depth.png";
  WriteFileAtomic(fs::path(dir) / color, png::EncodeRgb8(frame.rgb.data(), in.width, in.height));
  WriteFileAtomic(fs::path(dir) / depth,
                  png::EncodeGray16(frame.depth.data(), in.width, in.height));
  const std::string yaml = fmt::format(
      "# An aligned RGB-D frame: colour and depth on the colour camera's pixel grid (pinhole, "
      "undistorted).\n"
      "color: {}\ndepth: {}\nwidth: {}\nheight: {}\nfx: {}\nfy: {}\nppx: {}\nppy: "
      "{}\ndepth_scale_m: {}\n"
      "model: none\ncoeffs: [0, 0, 0, 0, 0]\n",
      color, depth, in.width, in.height, in.fx, in.fy, in.ppx, in.ppy, frame.depth_scale_m);
  const std::string path = (fs::path(dir) / (stem + ".yaml")).string();
  WriteFileAtomic(path, yaml);
  return path;
}

const std::string& CameraData::source() const {
  if (const auto* c = std::get_if<PointCloud>(&data)) return c->source;
  return std::get<RgbdFrame>(data).source;
}

std::vector<std::string> CameraFiles(const std::string& path, const std::string& open_path) {
  const std::string ext = Lower(fs::path(path).extension().string());
  if (ext != ".yaml" && ext != ".yml") return {path};
  const std::string file = open_path.empty() ? path : open_path;
  const YAML::Node root = LoadYamlMap(file);
  std::vector<std::string> out = {path};
  for (const char* key : {"color", "depth"}) {
    if (!root[key])
      throw InputError(InFile(file),
                       std::string("missing '") + key + "' (the PNG file, relative to this file)");
    out.push_back(
        (fs::path(path).parent_path() / YamlAs<std::string>(file, root[key], key, "a path"))
            .lexically_normal()
            .generic_string());
  }
  return out;
}

CameraData ReadCamera(const std::string& path) {
  const std::string ext = Lower(fs::path(path).extension().string());
  if (ext == ".ply") return {ReadPly(path)};
  if (ext == ".pcd") return {ReadPcd(path)};
  if (ext == ".yaml" || ext == ".yml") return {ReadRgbd(path)};
  throw InputError(InFile(path),
                   "unknown camera file type '" + ext +
                       "' (expected .ply, .pcd, or .yaml naming a colour and a depth PNG)");
}

}  // namespace stemcut::localize
