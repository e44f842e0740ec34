// CRC-32 (IEEE 802.3: reflected polynomial 0xEDB88320, initial and final XOR
// 0xFFFFFFFF), the checksum of parameter blobs and serial frames. Freestanding.
#pragma once

#include <cstddef>
#include <cstdint>

namespace stemcut::params {

// Continues a CRC: Crc32(b, n2, Crc32(a, n1)) == Crc32(a‖b). Start with 0.
constexpr uint32_t Crc32(const uint8_t* data, size_t size, uint32_t crc = 0) {
  crc = ~crc;
  for (size_t i = 0; i < size; ++i) {
    crc ^= data[i];
    for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

}  // namespace stemcut::params
