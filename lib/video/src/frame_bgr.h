// A decoded frame as a BGR image, for pictures a person looks at (contact
// sheets, the review page).
#pragma once

#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <string>

#include "stemcut/video/reader.h"
#include "stemcut/video/timing.h"

namespace stemcut::video::internal {

cv::Mat ToBgr(const FrameView& frame);

// Calls `fn` with each frame of `timing`'s video (`file`, or timing.path when
// empty) from the timing's first frame through frame `last`, in order, with
// its index in the video. A trial of a recording is reached by a seek to the
// keyframe before it, and its first frame found there by its time
// (TrialSpan::start_s); where the container cannot seek, or that frame is not
// found, the recording is decoded from its start.
void ForEachFrameThrough(const VideoTiming& timing, const std::string& file, int64_t last,
                         const std::function<void(const FrameView&)>& fn);

}  // namespace stemcut::video::internal
