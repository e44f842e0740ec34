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
#pragma once

#include <string>
#include <vector>

#include "stemcut/video/features.h"
#include "stemcut/video/timing.h"

namespace stemcut::video {

// One VideoTiming per laser cycle, in order, each with its TrialSpan. Throws
// InputError naming the file when it cannot be read, when no cycle is found,
// or when the stream falls short of the length the container declares.
std::vector<VideoTiming> TimeRecording(const std::string& path, const TimingOptions& options,
                                       const FeatureOptions& feature_options = {});

}  // namespace stemcut::video
