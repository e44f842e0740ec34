// Numbered image sequences from high-speed cameras, timed like videos.
//
// A sequence is named by its directory (every image in it, one extension,
// numbered frame_00001.png ... or 1.tif ...) or by a printf pattern
// (`run3/img_%05d.tif`, FFmpeg's image2 syntax). The frames must be
// numbered without gaps. Images hold no timestamps, so the times come from
// either
//   - a file `timestamps.csv` (or `.txt`) beside the frames: one time per
//     frame in seconds, in frame order, one per line (a CSV line's last
//     field; a first line that is not a number is a header), strictly
//     increasing; times are taken relative to the first, or
//   - the capture rate, `--frame-rate` (FeatureOptions::sequence_fps):
//     frame i is at i / rate.
// The timestamps file wins when both are given, and VideoInfo::time_source
// says which one was used.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace stemcut::video {

struct ImageSequence {
  std::string pattern;             // printf pattern of the frames, e.g. "run3/img_%05d.png"
  int64_t first_number = 0;        // number of the first frame
  std::vector<std::string> files;  // the frames, in order
  std::string timestamps_file;     // "" when there is none
};

// True when `path` names a sequence (a directory, or a pattern with %d).
bool IsImageSequencePath(const std::string& path);

// The frames `path` names. Throws InputError naming the path when it holds
// no images, mixes extensions, has a gap in its numbering or the numbers do
// not share one pattern.
ImageSequence FindImageSequence(const std::string& path);

// The file name `pattern` ("img_%05d.png") gives frame `number` ("img_00007.png").
std::string FrameFileName(const std::string& pattern, int64_t number);

// The times of a timestamps file, relative to the first (s). Throws
// InputError naming the file and line for anything but increasing finite
// numbers.
std::vector<double> ReadFrameTimestamps(const std::string& file);

}  // namespace stemcut::video
