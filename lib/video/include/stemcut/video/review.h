// Review material for one timed video, so a person can check a result in
// seconds: a plot of the thresholded signals over time with the thresholds and
// detected events marked, and a contact sheet of the frames around each event
// with the regions drawn on them.
#pragma once

#include <string>

#include "stemcut/plot/figure.h"
#include "stemcut/video/timing.h"

namespace stemcut::video {

// The signals plot: one panel per signal, events as vertical lines.
plot::Figure SignalsFigure(const VideoTiming& timing);

// PNG bytes of the contact sheet: for each detected event, the frames from two
// before to two after it (decoding the video again), labelled with frame
// number and timestamp, the event frame outlined.
// `video_path` is the file to read the frames from ("" = timing.path).
std::string ContactSheetPng(const VideoTiming& timing, int thumbnail_width_px = 240,
                            const std::string& video_path = "");

struct ReviewFiles {
  std::string signals_svg, signals_png, sheet_png;
};

// Writes <dir>/<video stem>.signals.svg, .signals.png and .sheet.png atomically.
ReviewFiles WriteReview(const VideoTiming& timing, const std::string& dir);

}  // namespace stemcut::video
