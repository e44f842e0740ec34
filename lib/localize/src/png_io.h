// PNG decoding and encoding for camera frames (libpng), internal to the
// localize library: 8-bit RGB colour and 16-bit grayscale depth.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace stemcut::localize::png {

struct Image {
  int width = 0, height = 0;
  int channels = 0;              // 1 gray, 3 RGB (alpha is stripped)
  int bit_depth = 0;             // 8 or 16
  std::vector<uint8_t> rgb;      // 8-bit images: width × height × channels
  std::vector<uint16_t> gray16;  // 16-bit gray: width × height, native byte order
};

// Decodes `bytes`; throws InputError naming `path` when they are not a PNG
// or not one of: 8-bit RGB, 8-bit RGBA, 16-bit gray.
Image Decode(const std::string& bytes, const std::string& path);

std::string EncodeRgb8(const uint8_t* rgb, int width, int height);
std::string EncodeGray16(const uint16_t* gray, int width, int height);

}  // namespace stemcut::localize::png
