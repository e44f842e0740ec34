// CRC-32 (IEEE 802.3: reflected polynomial 0xEDB88320, initial and final XOR
// 0xFFFFFFFF), the checksum of parameter blobs, stored records and serial
// frames. Table-driven, one byte per step (the 1 KiB table is built at
// compile time and lives in flash on the MCU). Freestanding.
#pragma once

#include <cstddef>
#include <cstdint>

namespace stemcut::params {

namespace crc32_detail {

struct Table {
  uint32_t entry[256];
};

constexpr Table MakeTable() {
  Table t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int bit = 0; bit < 8; ++bit) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    t.entry[i] = c;
  }
  return t;
}

inline constexpr Table kTable = MakeTable();

}  // namespace crc32_detail

// Continues a CRC: Crc32(b, n2, Crc32(a, n1)) == Crc32(a‖b). Start with 0.
constexpr uint32_t Crc32(const uint8_t* data, size_t size, uint32_t crc = 0) {
  crc = ~crc;
  for (size_t i = 0; i < size; ++i)
    crc = (crc >> 8) ^ crc32_detail::kTable.entry[(crc ^ data[i]) & 0xFFu];
  return ~crc;
}

// The check value of the standard: CRC-32("123456789") = 0xCBF43926.
static_assert(
    [] {
      constexpr uint8_t kCheck[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
      return Crc32(kCheck, sizeof kCheck) == 0xCBF43926u;
    }(),
    "CRC-32 check value");

}  // namespace stemcut::params
