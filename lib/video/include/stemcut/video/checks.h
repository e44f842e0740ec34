// Data checks on a study's video timings (the video rules of
// core/data_checks.h): events far weaker than the same event in the study's
// other videos, and events out of physical order.
#pragma once

#include <vector>

#include "stemcut/core/data_checks.h"
#include "stemcut/video/timing.h"

namespace stemcut::video {

// Flags, in the order of `timings`, then by rule. Each DataFlag::item is the
// timing's path.
std::vector<DataFlag> CheckTimings(const std::vector<const VideoTiming*>& timings);

}  // namespace stemcut::video
