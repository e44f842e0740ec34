// The review page: one self-contained HTML file (frames inline as JPEG data
// URIs, no network, no script from elsewhere) where an engineer checks each
// timed video and sets events by hand. For each video it lists the events
// with their scores, the reasons for missing ones, corrections already made
// and the data-check flags; a frame viewer steps through the frames around
// each event and frames spread over the whole video (for an event the
// detector missed). An event is set at the frame on screen, or marked as not
// having happened, with who and why; the page exports the corrections CSV
// that `stemcut time --corrections` and a manifest's videos.corrections read
// (docs/timing.md), corrections already applied included.
//
// Keys: Left/Right one frame (Shift: ten), Home/End, PageUp/PageDown the
// previous or next video, 1-4 set laser_on, pierce, detach, laser_off at the
// frame on screen, Shift+1-4 mark it as not having happened, U undoes the
// last edit of the video.
#pragma once

#include <string>
#include <vector>

#include "stemcut/video/timing.h"

namespace stemcut::video {

struct ReviewPageOptions {
  // Frames are scaled to this width, pixels; never enlarged. Range 64 to 1920.
  int frame_width_px = 480;
  // JPEG quality of the frames, 10 (small) to 100.
  int jpeg_quality = 80;
  // Frames shown on each side of each detected event, 0 to 100.
  int event_window_frames = 6;
  // Frames spread evenly over the whole video besides, 2 to 2000: where an
  // event the detector missed can be set.
  int overview_frames = 40;

  bool Validate(std::string* error) const;
};

struct ReviewVideo {
  const VideoTiming* timing =
      nullptr;                     // with corrections applied; its path names the video in the CSV
  std::string video_file;          // the file the frames are decoded from ("" = timing->path)
  std::vector<std::string> flags;  // data-check lines about this video
};

// The page's HTML. Decodes each video once for its frames; throws InputError
// when a video cannot be read.
std::string ReviewPageHtml(const std::vector<ReviewVideo>& videos, const std::string& title,
                           const ReviewPageOptions& options = {});

}  // namespace stemcut::video
