// Synthetic trial videos with known event times.
//
// The scene, in the frame's own pixels: a textured backdrop, a clip at the top
// holding a vertical stem, a red fruit hanging from it, a faint red guide dot
// where the beam meets the stem. At laser_on the stem glows at the spot (full
// brightness within a few milliseconds); smoke rises from it; the camera's
// auto-exposure may dip. At pierce a bright spot appears on the backdrop beside
// the stem on the beam line and grows. In cut trials, at detach the fruit and
// the stem below the spot fall from rest (d = g t^2 / 2 in pixels through
// px_per_mm). At laser_off the glow drops and fades and the exit spot goes
// out. Whole-frame effects: mains flicker, shake, sensor noise, and the codec's
// own compression.
//
// Frame times are written as the container's timestamps: constant rate, or
// variable (intervals jittered, some frames dropped). The ground truth is the
// moment of each event; a frame "shows" an event when its timestamp is at or
// after it.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "stemcut/video/accuracy.h"
#include "stemcut/video/writer.h"

namespace stemcut::synth {

struct TrialVideoOptions {
  int width = 384;          // pixels, even
  int height = 216;         // pixels, even
  double fps = 30.0;        // nominal frame rate, frames/s
  double duration_s = 2.0;  // length of the video, s
  video::VideoCodec codec = video::VideoCodec::kH264;
  bool vfr = false;                                 // jittered intervals and dropped frames
  double laser_on_s = 0.4;                          // when the laser fires, s
  std::optional<double> pierce_time_s = 0.6;        // t_p after laser_on; none = no pierce
  std::optional<double> cut_time_s = std::nullopt;  // t_c after laser_on; none = pierce trial
  double laser_off_after_s = 0.25;  // laser_off after pierce / detach (or the on-time limit)
  double max_on_time_s = 1.2;       // laser_off after laser_on when nothing happens
  double px_per_mm = 0.0;           // scene scale; 0 = height / 125
  double noise_sigma = 2.0;         // sensor noise, 8-bit levels
  double flicker = 0.0;             // mains flicker amplitude, fraction of brightness
  double flicker_hz = 100.0;        // 100 (50 Hz mains) or 120 (60 Hz)
  double shake_px = 0.0;            // camera shake amplitude, pixels
  bool smoke = false;
  bool exposure_dip = false;  // auto-exposure dips after laser_on
  uint64_t seed = 1;

  bool Validate(std::string* error) const;
};

using video::VideoTruth;

// Renders and writes the video (atomically) and returns its truth.
VideoTruth WriteTrialVideo(const std::string& path, const TrialVideoOptions& options);

// The standard suite: one entry per case the timing must handle (frame rates,
// CFR and VFR, codecs, noise, flicker, shake, smoke, exposure dip, no-pierce
// and cut trials). names are file names without directory.
struct SuiteEntry {
  std::string name;
  TrialVideoOptions options;
};
std::vector<SuiteEntry> StandardSuite(uint64_t seed);

}  // namespace stemcut::synth
