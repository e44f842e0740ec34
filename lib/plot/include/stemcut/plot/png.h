// PNG encoding of 8-bit images (libpng), deterministic: no time chunk, fixed
// compression settings.
#pragma once

#include <cstdint>
#include <string>

namespace stemcut::plot {

// PNG bytes of a width × height image of 3-byte BGR pixels, rows `stride` bytes apart.
// compression_level: zlib's 0 (none) .. 9 (smallest, slowest); 1 is several
// times faster than 6 on noisy camera frames.
std::string EncodePngBgr(const uint8_t* pixels, int width, int height, size_t stride,
                         int compression_level = 6);

}  // namespace stemcut::plot
