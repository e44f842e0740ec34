// A decoded frame as a BGR image, for pictures a person looks at (contact
// sheets, the review page).
#pragma once

#include <opencv2/core.hpp>

#include "stemcut/video/reader.h"

namespace stemcut::video::internal {

cv::Mat ToBgr(const FrameView& frame);

}  // namespace stemcut::video::internal
