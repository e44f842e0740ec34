// JPEG encoding of 8-bit images (libjpeg), deterministic: baseline, fixed
// quality, no metadata beyond the JFIF header. For photographs of a scene
// (video frames), where PNG is several times larger.
#pragma once

#include <cstdint>
#include <string>

namespace stemcut::plot {

// JPEG bytes of a width × height image of 3-byte BGR pixels, rows `stride`
// bytes apart. quality: libjpeg's 1 (smallest) .. 100 (best).
std::string EncodeJpegBgr(const uint8_t* pixels, int width, int height, size_t stride,
                          int quality = 80);

}  // namespace stemcut::plot
