// Long recordings holding several laser cycles (a camera left running over a
// session), split into one timed trial per cycle in bounded memory.
//
// One streamed pass over the cell grid (features.h). The scene at rest is a
// per-cell reference that follows slow changes (trial_rest_tau_s): every
// cell while nothing is lit, and the unlit cells always. A frame shows glow
// when at least one cell is on_min_rise above its rest level and at most
// trial_max_glow_fraction of the cells are (a larger change is the scene
// changing: a hand, a light switched on). Two glow frames in a row open a
// cycle; it ends when no glow has been seen for trial_gap_s (or after
// trial_max_s, with a warning). Only the frames of the current cycle and the
// trial_preroll_s before it are kept: between cycles the older frames are
// dropped. Each cycle's frames, preroll included, are then timed by the
// detector as a video of their own (timing.h): its baseline is the preroll,
// its events carry the recording's frame numbers and timestamps.
//
// Memory is the grid of the longest cycle plus its preroll (3 bytes per cell
// per frame), whatever the recording's length.
//
// Windowed decoding. Between cycles nothing needs every frame, so a
// recording whose stream has B-frames is read twice: a skim first (B-frames
// not decoded, no loop filter, luma only: about half the cost of a decode)
// runs the same cycle finder to see where the cycles are; then each cycle,
// from trial_rest_tau_s × 3 before its preroll to the end of its gap, is
// decoded in full from the keyframe before it and found and timed again,
// exactly as in one pass over every frame. The frames are numbered by the
// skim's record of every packet's time (8 bytes per frame). When a seek
// cannot be checked (the container cannot seek, a frame comes out where the
// skim did not see it, a packet has no timestamp, the skim met damaged
// packets), the recording is decoded whole instead. Lights too short for the
// skim to see (under about two of its frames) are not in its windows, so the
// note of lights left out may miss them.
#pragma once

#include <string>
#include <vector>

#include "stemcut/video/features.h"
#include "stemcut/video/timing.h"

namespace stemcut::video {

// How a recording is decoded.
enum class RecordingDecode {
  kAuto,      // windowed when the stream has B-frames (else a skim costs about a full decode)
  kWindowed,  // a skim, then in full around each cycle (whole when a seek cannot be checked)
  kWhole,     // every frame in full, once
};
inline constexpr RecordingDecode kRecordingDecodes[] = {
    RecordingDecode::kAuto, RecordingDecode::kWindowed, RecordingDecode::kWhole};
// "auto", "windowed", "whole".
const char* RecordingDecodeName(RecordingDecode decode);

// What a TimeRecording decoded.
struct RecordingReport {
  bool windowed = false;               // a skim and windows, else the whole recording
  int64_t frames = 0;                  // frames of the recording
  int64_t frames_skimmed = 0;          // frames the skim decoded (no B-frames)
  int64_t frames_decoded_in_full = 0;  // frames decoded in full (the windows, or every frame)
  std::string fallback;  // why the recording was decoded whole, when windowed was asked
};

// One VideoTiming per laser cycle, in order, each with its TrialSpan. Throws
// InputError naming the file when it cannot be read, when no cycle is found,
// or when the stream falls short of the length the container declares.
std::vector<VideoTiming> TimeRecording(const std::string& path, const TimingOptions& options,
                                       const FeatureOptions& feature_options = {},
                                       RecordingDecode decode = RecordingDecode::kAuto,
                                       RecordingReport* report = nullptr);

}  // namespace stemcut::video
