// Writing videos with explicit per-frame timestamps (constant or variable frame
// rate), through FFmpeg's libraries: H.264 (libx264) or Motion JPEG. Used by
// the synthetic-video generator; the output is deterministic for the same
// frames (one encoder thread).
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <string_view>

namespace stemcut::video {

enum class VideoCodec { kH264, kMjpeg };
const char* ToString(VideoCodec codec);
bool FromString(std::string_view name, VideoCodec* codec);

struct WriterOptions {
  VideoCodec codec = VideoCodec::kH264;
  int width = 640;               // pixels, even
  int height = 360;              // pixels, even
  double fps_nominal = 30.0;     // frames/s the stream declares; frames carry their own PTS
  int ticks_per_second = 90000;  // timestamp resolution of the stream (the container may round)
  int quality = 23;              // H.264: CRF (0 lossless .. 51); MJPEG: qscale (2 best .. 31)
  int gop_frames = 60;           // H.264 keyframe interval, frames

  bool Validate(std::string* error) const;
};

class VideoWriter {
 public:
  // Opens `path` for writing; the container follows the extension (.mp4, .mkv, .avi).
  VideoWriter(const std::string& path, const WriterOptions& options);
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // Appends a BGR frame of the configured size, presented at pts_s (seconds,
  // strictly increasing).
  void Write(const cv::Mat& bgr, double pts_s);

  // Flushes the encoder, finishes the file and renames it into place.
  // Destroying a writer that was not closed discards the partial file.
  void Close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stemcut::video
