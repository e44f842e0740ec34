// Reading trial videos frame by frame, with each frame's presentation timestamp.
//
// Frames are decoded through FFmpeg's libraries and handed out as planar YUV
// (the decoder's own planes, no colour conversion): the timing work measures
// brightness and redness in a few regions, so converting every full frame to
// BGR, as cv::VideoCapture always does, would be wasted work. Images that a
// person looks at (contact sheets) are converted one frame at a time.
//
// Timestamps come from the container, never from frame index / nominal fps. A
// frame without a usable timestamp (missing, or not after the previous one) is
// marked unknown rather than given a guessed time.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace stemcut::video {

struct VideoInfo {
  std::string path;
  int width = 0;                  // decoded frame width, pixels
  int height = 0;                 // decoded frame height, pixels
  double fps_nominal = 0.0;       // the stream's frame rate, frames/s: the container's average
                                  // here; a timing replaces it with the median interval's rate
                                  // when the timestamps are uneven (variable frame rate)
  int64_t container_frames = -1;  // frame count the container states, -1 when it does not
  double declared_duration_s =
      -1.0;  // length the container states (video stream, else file), -1 when none
  // The container's timestamp of the stream's start, s. Frame times are
  // counted from it (a player's position): a file whose first frame is
  // stamped 11.5 s has it at 0.
  double start_time_s = 0.0;
  std::string codec;              // e.g. "h264", "mjpeg"
  std::string pixel_format;       // the decoder's pixel format, e.g. "yuv420p"
  double timestamp_tick_s = 0.0;  // resolution of the stream's timestamps (its time base), s
  // Where the frame times come from: "container", or for an image sequence
  // "frame rate" (ReaderOptions::sequence_fps) or "timestamps file".
  std::string time_source = "container";
  // The stream reorders frames (it has B-frames): a skim (ReaderOptions::skim)
  // then leaves out the frames no other frame is predicted from.
  bool has_b_frames = false;
};

// One decoded frame, valid until the next call to VideoReader::Next.
struct FrameView {
  int64_t index = 0;   // 0-based index of the frame in presentation order; -1 when unknown (a skim)
  double pts_s = 0.0;  // presentation time relative to the stream start, s
  bool pts_known = false;  // false: the container gave no usable timestamp
  bool keyframe = false;   // decodable on its own (an intra frame)
  int width = 0;
  int height = 0;
  const uint8_t* y = nullptr;  // luma plane
  int y_stride = 0;
  const uint8_t* u = nullptr;  // Cb plane
  const uint8_t* v = nullptr;  // Cr plane
  int uv_stride = 0;
  int chroma_shift_x = 1;  // log2 of horizontal chroma subsampling (1 for 4:2:0)
  int chroma_shift_y = 1;  // log2 of vertical chroma subsampling (1 for 4:2:0)
};

struct ReaderOptions {
  int decoder_threads = 1;  // FFmpeg decoder threads for this video; ≥ 1
  // Capture rate of an image sequence (sequence.h), frames/s; 0 = none (then
  // the sequence needs a timestamps file). Unused for videos.
  double sequence_fps = 0.0;
  // A cheap first look at a video (not an image sequence): B-frames are not
  // decoded and the loop filter is skipped, so fewer frames come out, a little
  // blurred, and their index is unknown (-1). The time of every packet is kept
  // (8 bytes per frame), so that SeekToKeyframe can number the frames decoded
  // after it. For finding where to look, never for timing.
  bool skim = false;
};

class VideoReader {
 public:
  // Opens `path`: a video file or an image sequence (sequence.h). Throws
  // InputError naming the file when it is missing, empty, not a video or has
  // no decodable video stream, and for a sequence without a time source.
  explicit VideoReader(const std::string& path, const ReaderOptions& options = {});
  ~VideoReader();
  VideoReader(const VideoReader&) = delete;
  VideoReader& operator=(const VideoReader&) = delete;

  const VideoInfo& info() const;

  // The next frame, or false at the end of the stream. Damaged packets are
  // skipped and counted; the stream ends where the file ends.
  bool Next(FrameView* frame);

  // Packets the decoder rejected so far (a truncated or damaged file).
  int64_t decode_errors() const;

  // Decodes every frame, in full, from the last keyframe at or before `pts_s`
  // (a frame time as FrameView::pts_s; a container without an index of
  // keyframes may land elsewhere: check FrameView::keyframe and pts_s). After
  // a skim read to its end, the frames are numbered by its packet times (a
  // frame whose time the skim did not see has index -1); otherwise, and when
  // a packet had no timestamp or two had the same, their index is -1. False,
  // with nothing changed, for an image sequence or a container that cannot
  // seek.
  bool SeekToKeyframe(double pts_s);
  // The video packets a skim has read so far (one per frame).
  int64_t skimmed_packets() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stemcut::video
