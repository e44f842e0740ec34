// What the timing needs from every frame, kept for the whole video: the mean
// luma, Cb and Cr of each cell of a coarse grid (cells of cell_px × cell_px
// pixels, about 160 cells across), and the frame's timestamp.
//
// One decode pass fills it; event detection and automatic region finding then
// work on it without decoding again. Memory is 3 bytes per cell per frame
// (about 43 KB per 720p frame, 100 MB for 10 s at 240 fps).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "stemcut/video/reader.h"

namespace stemcut::video {

// A rectangle in pixels of the decoded frame.
// The largest x + width (or y + height) a region may reach, px: far beyond
// any camera, and small enough that no sum of coordinates overflows an int.
inline constexpr long long kMaxRoiExtentPx = 100000;

struct Roi {
  int x = 0;
  int y = 0;
  int width = 0;
  int height = 0;

  bool empty() const { return width <= 0 || height <= 0; }
  // "x,y,w,h"
  std::string ToString() const;
};

// Parses "x,y,w,h" (integers, w and h > 0). False with *error set otherwise.
bool ParseRoi(const std::string& text, Roi* roi, std::string* error);

struct FeatureOptions {
  int target_cells_across = 160;  // the grid has about this many cells across; 16..1024
  int decoder_threads = 1;        // FFmpeg threads per video; ≥ 1
  double sequence_fps = 0.0;  // capture rate of image sequences, frames/s; 0 = none (sequence.h)

  bool Validate(std::string* error) const;
};

struct VideoFeatures {
  VideoInfo info;
  int cell_px = 2;  // cell edge, pixels (even)
  int cols = 0;     // cells across
  int rows = 0;     // cells down
  int64_t frames = 0;
  int64_t first_frame = 0;    // the video's index of frame 0 here (a window of a long recording)
  std::vector<double> pts_s;  // per frame; unknown timestamps filled in (see pts_known)
  std::vector<uint8_t> pts_known;  // per frame: 1 = from the container, 0 = interpolated
  std::vector<uint8_t> luma;       // frames × rows × cols, mean Y of each cell
  std::vector<uint8_t> cb;         // frames × rows × cols, mean Cb
  std::vector<uint8_t> cr;         // frames × rows × cols, mean Cr
  int64_t decode_errors = 0;

  size_t cells() const { return static_cast<size_t>(cols) * rows; }
  const uint8_t* Luma(int64_t frame) const { return luma.data() + frame * cells(); }
  const uint8_t* Cb(int64_t frame) const { return cb.data() + frame * cells(); }
  const uint8_t* Cr(int64_t frame) const { return cr.data() + frame * cells(); }
};

// Decodes `path` once and fills the grid. Throws InputError naming the file
// when it cannot be read, has no frames or no frame has a timestamp.
VideoFeatures ExtractFeatures(const std::string& path, const FeatureOptions& options = {});

// Decodes a video frame by frame into its cell grid, for recordings too long
// to keep whole (trials.h): the caller keeps the frames it needs.
class FeatureStream {
 public:
  // Opens `path` (checks as ExtractFeatures). Throws InputError naming the
  // file. A skim (ReaderOptions::skim) fills the luma only.
  FeatureStream(const std::string& path, const FeatureOptions& options = {}, bool skim = false);
  ~FeatureStream();
  FeatureStream(const FeatureStream&) = delete;
  FeatureStream& operator=(const FeatureStream&) = delete;

  // The video's info and the grid's layout, without frames.
  const VideoFeatures& layout() const;
  // Appends the next frame to `*features` (of this layout); false at the end.
  bool AppendNext(VideoFeatures* features);
  int64_t frames_read() const;
  int64_t decode_errors() const;
  // The frames of the stream by its packets, once a skim has read it all.
  int64_t skimmed_packets() const;
  // The presentation index of the frame appended last; -1 in a skim.
  int64_t last_index() const;
  // Whether the frame appended last is a keyframe.
  bool last_keyframe() const;
  // After a skim read to its end, the frames from the keyframe at or before
  // `pts_s` in full (VideoReader::SeekToKeyframe); false when it cannot.
  bool SeekToKeyframe(double pts_s);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Throws InputError naming the file when a stream gave no frames.
void CheckHasFrames(const std::string& path, int64_t frames, int64_t decode_errors);

// Drops the first `n` frames (first_frame moves on by n).
void DropFrontFrames(VideoFeatures* features, int64_t n);

// Throws InputError when a stream of `frames` frames ending at `last_pts_s`
// falls well short of the length the container declares: a file cut short
// (copied while still being written, a transfer stopped) can decode cleanly
// up to the cut, since Matroska and AVI keep their header. The stream must
// reach the declared length less a frame and a 10% allowance for containers
// that round or count the audio. (Frame counts are not compared: AVI headers
// state them in units that vary by writer.)
void CheckStreamComplete(const std::string& path, const VideoInfo& info, int64_t frames,
                         double last_pts_s);

// Fills unknown timestamps by linear interpolation between the nearest known
// neighbours (extrapolating with the median interval at the ends). Throws
// InputError when no frame has a known timestamp.
void FillUnknownTimestamps(const std::string& path, std::vector<double>* pts_s,
                           const std::vector<uint8_t>& pts_known);

}  // namespace stemcut::video
