#include "stemcut/video/features.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <utility>

#include "stemcut/core/error.h"
#include "stemcut/core/number.h"
#include "stemcut/video/sequence.h"

namespace stemcut::video {

std::string Roi::ToString() const {
  return std::to_string(x) + "," + std::to_string(y) + "," + std::to_string(width) + "," +
         std::to_string(height);
}

bool ParseRoi(const std::string& text, Roi* roi, std::string* error) {
  int values[4];
  size_t start = 0;
  for (int i = 0; i < 4; ++i) {
    const size_t comma = text.find(',', start);
    const bool last = i == 3;
    if (last != (comma == std::string::npos)) {
      *error = "expected x,y,w,h (four integers), got '" + text + "'";
      return false;
    }
    const auto count = ParseCount(text.substr(start, last ? std::string::npos : comma - start));
    if (!count || *count > kMaxRoiExtentPx) {
      *error = "expected x,y,w,h (four integers ≥ 0), got '" + text + "'";
      return false;
    }
    values[i] = static_cast<int>(*count);
    start = comma + 1;
  }
  if (values[2] == 0 || values[3] == 0) {
    *error = "ROI '" + text + "' has zero width or height";
    return false;
  }
  if (static_cast<long long>(values[0]) + values[2] > kMaxRoiExtentPx ||
      static_cast<long long>(values[1]) + values[3] > kMaxRoiExtentPx) {
    *error = "ROI '" + text + "' reaches beyond " + std::to_string(kMaxRoiExtentPx) + " px";
    return false;
  }
  *roi = Roi{values[0], values[1], values[2], values[3]};
  return true;
}

bool FeatureOptions::Validate(std::string* error) const {
  if (target_cells_across < 16 || target_cells_across > 1024) {
    *error = "target_cells_across must be in [16, 1024]";
    return false;
  }
  if (decoder_threads < 1) {
    *error = "decoder_threads must be ≥ 1";
    return false;
  }
  if (!(sequence_fps == 0.0 || (sequence_fps > 0.0 && sequence_fps <= 1e7))) {
    *error = "the frame rate of image sequences must be in (0, 10000000] frames/s";
    return false;
  }
  return true;
}

void FillUnknownTimestamps(const std::string& path, std::vector<double>* pts_s,
                           const std::vector<uint8_t>& pts_known) {
  std::vector<double>& t = *pts_s;
  const int64_t n = static_cast<int64_t>(t.size());
  std::vector<int64_t> known;
  for (int64_t i = 0; i < n; ++i) {
    if (pts_known[i]) known.push_back(i);
  }
  if (known.empty()) {
    throw InputError(InFile(path), "no frame has a presentation timestamp");
  }
  std::vector<double> intervals;
  for (size_t k = 1; k < known.size(); ++k) {
    intervals.push_back((t[known[k]] - t[known[k - 1]]) /
                        static_cast<double>(known[k] - known[k - 1]));
  }
  double median_interval = 0.0;
  if (!intervals.empty()) {
    std::nth_element(intervals.begin(), intervals.begin() + intervals.size() / 2, intervals.end());
    median_interval = intervals[intervals.size() / 2];
  }
  if (known.size() == 1 && n > 1) {
    throw InputError(InFile(path),
                     "only one frame has a presentation timestamp; frame times are unknown");
  }
  for (int64_t i = 0; i < n; ++i) {
    if (pts_known[i]) continue;
    const auto after = std::lower_bound(known.begin(), known.end(), i);
    if (after == known.begin()) {
      t[i] = t[*after] - static_cast<double>(*after - i) * median_interval;
    } else if (after == known.end()) {
      const int64_t before = known.back();
      t[i] = t[before] + static_cast<double>(i - before) * median_interval;
    } else {
      const int64_t a = *(after - 1), b = *after;
      t[i] = t[a] + (t[b] - t[a]) * static_cast<double>(i - a) / static_cast<double>(b - a);
    }
  }
}

namespace fs = std::filesystem;

namespace {

// Mean of every cell_w × cell_h cell of a plane, rounded, into out (rows × cols).
// Rows of a cell are first added column by column into 16-bit sums (a loop
// compilers vectorise; 255 × cell_h fits for cell_h ≤ 257), then each cell's
// columns are added: about one add per pixel, against OpenCV's INTER_AREA
// resize which costs several times more on this shape. Square cells of the
// common sizes go through an instance with the size fixed at compile time,
// where the per-cell sum unrolls and the division is a multiply or a shift
// (the same integers, so the same means; the cells are a third of the cost
// beyond decoding a 720p frame otherwise).
template <int kFixed>
void CellMeansOf(const uint8_t* plane, int stride, int cell_w_any, int cell_h_any, int cols,
                 int rows, std::vector<uint16_t>* scratch, uint8_t* out) {
  const int cell_w = kFixed > 0 ? kFixed : cell_w_any;
  const int cell_h = kFixed > 0 ? kFixed : cell_h_any;
  const int width = cols * cell_w;
  scratch->assign(width, 0);
  uint16_t* acc = scratch->data();
  const uint32_t area = static_cast<uint32_t>(cell_w * cell_h);
  for (int r = 0; r < rows; ++r) {
    std::fill(acc, acc + width, 0);
    for (int y = r * cell_h; y < (r + 1) * cell_h; ++y) {
      const uint8_t* row = plane + static_cast<ptrdiff_t>(y) * stride;
      for (int x = 0; x < width; ++x) acc[x] = static_cast<uint16_t>(acc[x] + row[x]);
    }
    for (int c = 0; c < cols; ++c) {
      uint32_t sum = 0;
      const uint16_t* cell = acc + c * cell_w;
      for (int x = 0; x < cell_w; ++x) sum += cell[x];
      out[r * cols + c] = static_cast<uint8_t>((sum + area / 2) / area);
    }
  }
}

void CellMeans(const uint8_t* plane, int stride, int cell_w, int cell_h, int cols, int rows,
               std::vector<uint16_t>* scratch, uint8_t* out) {
  using Means = void (*)(const uint8_t*, int, int, int, int, int, std::vector<uint16_t>*, uint8_t*);
  // The square sizes with an instance of their own; any other cell takes the general one.
  static constexpr std::pair<int, Means> kSquare[] = {
      {1, &CellMeansOf<1>}, {2, &CellMeansOf<2>}, {3, &CellMeansOf<3>},   {4, &CellMeansOf<4>},
      {6, &CellMeansOf<6>}, {8, &CellMeansOf<8>}, {12, &CellMeansOf<12>}, {16, &CellMeansOf<16>}};
  Means means = &CellMeansOf<0>;
  for (const auto& [size, fixed] : kSquare) {
    if (cell_w == size && cell_h == size) means = fixed;
  }
  means(plane, stride, cell_w, cell_h, cols, rows, scratch, out);
}

}  // namespace

namespace {

// An EBML variable-length integer (Matroska's element IDs and sizes) at
// `p`: its length in bytes (0 if malformed or past `end`) and its value
// without the length marker; `unknown` when every value bit is set (a size
// left open by a live writer).
size_t ReadVint(const unsigned char* p, const unsigned char* end, uint64_t* value, bool* unknown) {
  if (p >= end || *p == 0) return 0;
  size_t length = 1;
  while (!(*p & (0x80 >> (length - 1)))) ++length;
  if (p + length > end) return 0;
  uint64_t v = *p & (0xFF >> length);
  bool all_ones = v == (0xFFu >> length);
  for (size_t i = 1; i < length; ++i) {
    v = v << 8 | p[i];
    all_ones = all_ones && p[i] == 0xFF;
  }
  *value = v;
  *unknown = all_ones;
  return length;
}

// The bytes the container's header says the file holds, or 0 when it does
// not say: an AVI is a RIFF chunk with its size in its header (a size of 0,
// left by writers that cannot seek back, says nothing; files past 1 GiB go
// on in further 'AVIX' chunks, and only the first is counted); a Matroska
// file is an EBML header followed by a Segment element with its size (an
// unknown size, as live writers leave it, says nothing); an MP4 (ISO base
// media, 'ftyp' first) is a sequence of top-level boxes, each with its size
// (a size of 0 runs to the end of the file), and the declared length is the
// end of the first box that reaches or passes the end of the file (file_size,
// the caller's stat of it).
uint64_t DeclaredBytes(const std::string& path, uint64_t file_size) {
  std::ifstream in(path, std::ios::binary);
  unsigned char head[256] = {};
  in.read(reinterpret_cast<char*>(head), sizeof head);
  const unsigned char* end = head + in.gcount();
  if (end - head >= 8 && std::memcmp(head + 4, "ftyp", 4) == 0) {
    uint64_t at = 0;
    while (at < file_size) {
      unsigned char box[16] = {};
      in.clear();
      in.seekg(static_cast<std::streamoff>(at));
      in.read(reinterpret_cast<char*>(box), sizeof box);
      if (in.gcount() < 8) return at + 8;  // a box header cut short
      uint64_t size =
          uint64_t{box[0]} << 24 | uint64_t{box[1]} << 16 | uint64_t{box[2]} << 8 | box[3];
      if (size == 1) {  // a 64-bit size follows the type
        if (in.gcount() < 16) return at + 16;
        size = 0;
        for (int i = 8; i < 16; ++i) size = size << 8 | box[i];
        if (size < 16) return 0;
      } else if (size == 0) {
        return 0;  // to the end of the file
      } else if (size < 8) {
        return 0;  // not a box: leave it to the demuxer
      }
      if (size > file_size - at) return at + size;
      at += size;
    }
    return file_size;
  }
  if (end - head >= 12 && std::memcmp(head, "RIFF", 4) == 0 &&
      std::memcmp(head + 8, "AVI ", 4) == 0) {
    const uint64_t size = uint64_t{head[4]} | uint64_t{head[5]} << 8 | uint64_t{head[6]} << 16 |
                          uint64_t{head[7]} << 24;
    return size == 0 ? 0 : size + 8;
  }
  static constexpr unsigned char kEbml[4] = {0x1A, 0x45, 0xDF, 0xA3},
                                 kSegment[4] = {0x18, 0x53, 0x80, 0x67};
  if (end - head < 4 || std::memcmp(head, kEbml, 4) != 0) return 0;
  uint64_t header_size = 0, segment_size = 0;
  bool unknown = false;
  const unsigned char* p = head + 4;
  const size_t n = ReadVint(p, end, &header_size, &unknown);
  if (n == 0 || unknown || header_size > static_cast<uint64_t>(end - p - n)) return 0;
  p += n + header_size;
  if (end - p < 4 || std::memcmp(p, kSegment, 4) != 0) return 0;
  p += 4;
  const size_t m = ReadVint(p, end, &segment_size, &unknown);
  if (m == 0 || unknown) return 0;
  return static_cast<uint64_t>(p + m - head) + segment_size;
}

// A file shorter than its header declares was cut, however cleanly what is
// left decodes (checked before decoding).
void CheckDeclaredBytes(const std::string& path) {
  std::error_code ec;
  const uint64_t size = fs::file_size(path, ec);
  if (ec) return;
  const uint64_t declared = DeclaredBytes(path, size);
  if (declared == 0 || size >= declared) return;
  throw InputError(
      InFile(path),
      fmt::format(
          "the file has {} bytes but its header declares {}: truncated, or still being written",
          size, declared));
}

}  // namespace

struct FeatureStream::Impl {
  std::string path;
  VideoReader reader;
  VideoFeatures layout;
  std::vector<uint16_t> scratch;
  int64_t frames = 0;
  int64_t last_index = -1;
  bool last_keyframe = false;
  bool skim = false;
  Impl(const std::string& p, const FeatureOptions& o, bool skim_first)
      : path(p),
        reader(p, ReaderOptions{o.decoder_threads, o.sequence_fps, skim_first}),
        skim(skim_first) {}
};

FeatureStream::FeatureStream(const std::string& path, const FeatureOptions& options, bool skim) {
  std::string error;
  if (!options.Validate(&error)) throw InputError(error);
  impl_ = std::make_unique<Impl>(path, options, skim);
  if (!IsImageSequencePath(path)) CheckDeclaredBytes(path);
  VideoFeatures& f = impl_->layout;
  f.info = impl_->reader.info();
  const int across =
      static_cast<int>(std::lround(f.info.width / double(options.target_cells_across)));
  f.cell_px = std::max(2, across + (across % 2));
  f.cols = f.info.width / f.cell_px;
  f.rows = f.info.height / f.cell_px;
  if (f.cols < 1 || f.rows < 1) {
    throw InputError(InFile(path), "frame too small (" + std::to_string(f.info.width) + "x" +
                                       std::to_string(f.info.height) + ")");
  }
}

FeatureStream::~FeatureStream() = default;

const VideoFeatures& FeatureStream::layout() const {
  return impl_->layout;
}

int64_t FeatureStream::frames_read() const {
  return impl_->frames;
}

int64_t FeatureStream::decode_errors() const {
  return impl_->reader.decode_errors();
}

int64_t FeatureStream::skimmed_packets() const {
  return impl_->reader.skimmed_packets();
}

int64_t FeatureStream::last_index() const {
  return impl_->last_index;
}

bool FeatureStream::last_keyframe() const {
  return impl_->last_keyframe;
}

bool FeatureStream::SeekToKeyframe(double pts_s) {
  if (!impl_->reader.SeekToKeyframe(pts_s)) return false;
  impl_->skim = false;
  return true;
}

bool FeatureStream::AppendNext(VideoFeatures* f) {
  FrameView frame;
  if (!impl_->reader.Next(&frame)) {
    f->decode_errors = impl_->reader.decode_errors();
    return false;
  }
  if (frame.width != f->info.width || frame.height != f->info.height) {
    throw InputError(InFile(impl_->path),
                     "frame size changes mid-stream at frame " + std::to_string(frame.index));
  }
  const size_t cells = f->cells();
  const size_t at = f->luma.size();
  f->luma.resize(at + cells);
  f->cb.resize(at + cells);
  f->cr.resize(at + cells);
  const int chroma_w = f->cell_px >> frame.chroma_shift_x,
            chroma_h = f->cell_px >> frame.chroma_shift_y;
  CellMeans(frame.y, frame.y_stride, f->cell_px, f->cell_px, f->cols, f->rows, &impl_->scratch,
            &f->luma[at]);
  impl_->last_index = frame.index;
  impl_->last_keyframe = frame.keyframe;
  if (!impl_->skim) {
    CellMeans(frame.u, frame.uv_stride, chroma_w, chroma_h, f->cols, f->rows, &impl_->scratch,
              &f->cb[at]);
    CellMeans(frame.v, frame.uv_stride, chroma_w, chroma_h, f->cols, f->rows, &impl_->scratch,
              &f->cr[at]);
  }
  f->pts_s.push_back(frame.pts_s);
  f->pts_known.push_back(frame.pts_known ? 1 : 0);
  ++f->frames;
  ++impl_->frames;
  f->decode_errors = impl_->reader.decode_errors();
  return true;
}

void CheckHasFrames(const std::string& path, int64_t frames, int64_t decode_errors) {
  if (frames > 0) return;
  throw InputError(InFile(path), "the video has no decodable frames" +
                                     std::string(decode_errors ? " (damaged or truncated)" : ""));
}

void DropFrontFrames(VideoFeatures* f, int64_t n) {
  n = std::clamp<int64_t>(n, 0, f->frames);
  if (n == 0) return;
  const auto cells = static_cast<std::ptrdiff_t>(f->cells());
  f->luma.erase(f->luma.begin(), f->luma.begin() + n * cells);
  f->cb.erase(f->cb.begin(), f->cb.begin() + n * cells);
  f->cr.erase(f->cr.begin(), f->cr.begin() + n * cells);
  f->pts_s.erase(f->pts_s.begin(), f->pts_s.begin() + n);
  f->pts_known.erase(f->pts_known.begin(), f->pts_known.begin() + n);
  f->frames -= n;
  f->first_frame += n;
}

void CheckStreamComplete(const std::string& path, const VideoInfo& info, int64_t frames,
                         double last_pts_s) {
  // Containers state the length from their own zero (Matroska: the end
  // time) or from the stream's start (MP4): the stream's end, on the
  // container's clock, must reach either.
  const double interval = frames > 1 ? last_pts_s / static_cast<double>(frames - 1) : 0.0;
  const double end_s = std::max(0.0, info.start_time_s) + last_pts_s + interval;
  if (info.declared_duration_s > 0.0 && frames > 1 && end_s < 0.9 * info.declared_duration_s) {
    throw InputError(InFile(path),
                     fmt::format("the video stream ends at {:.3f} s ({} frames) but the file "
                                 "declares {:.3f} s: truncated, or still being written",
                                 end_s, frames, info.declared_duration_s));
  }
}

VideoFeatures ExtractFeatures(const std::string& path, const FeatureOptions& options) {
  FeatureStream stream(path, options);
  VideoFeatures f = stream.layout();
  const size_t cells = f.cells();
  if (f.info.container_frames > 0) {  // one allocation instead of a growing copy
    const size_t expected = static_cast<size_t>(f.info.container_frames + 2) * cells;
    f.luma.reserve(expected);
    f.cb.reserve(expected);
    f.cr.reserve(expected);
    f.pts_s.reserve(f.info.container_frames + 2);
    f.pts_known.reserve(f.info.container_frames + 2);
  }
  while (stream.AppendNext(&f)) {
  }
  CheckHasFrames(path, f.frames, f.decode_errors);
  FillUnknownTimestamps(path, &f.pts_s, f.pts_known);
  CheckStreamComplete(path, f.info, f.frames, f.pts_s.back());
  return f;
}

}  // namespace stemcut::video
