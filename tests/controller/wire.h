// The serial link's framing as the host sees it, written from link.h's
// description alone (COBS, then 0x00; type, seq, body, CRC-32 LE), apart
// from the controller's own encoder and decoder, so tests that use it check
// the controller against the documented wire format rather than against
// itself.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

namespace stemcut::wire {

inline uint32_t Crc32(const std::vector<uint8_t>& data) {
  uint32_t crc = 0xFFFFFFFFu;
  for (uint8_t b : data) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) crc = crc & 1u ? (crc >> 1) ^ 0xEDB88320u : crc >> 1;
  }
  return crc ^ 0xFFFFFFFFu;
}

// A whole frame: COBS(type, seq, body, CRC) and the 0x00 delimiter.
inline std::vector<uint8_t> Frame(uint8_t type, uint8_t seq,
                                  const std::vector<uint8_t>& body = {}) {
  std::vector<uint8_t> payload = {type, seq};
  payload.insert(payload.end(), body.begin(), body.end());
  const uint32_t crc = Crc32(payload);
  for (int i = 0; i < 4; ++i) payload.push_back(static_cast<uint8_t>(crc >> (8 * i)));
  std::vector<uint8_t> out = {0};  // each block's code byte is filled in when the block ends
  size_t code_at = 0;
  uint8_t code = 1;
  for (uint8_t b : payload) {
    if (b != 0) {
      out.push_back(b);
      ++code;
    }
    if (b == 0 || code == 0xFF) {
      out[code_at] = code;
      code_at = out.size();
      out.push_back(0);
      code = 1;
    }
  }
  out[code_at] = code;
  out.push_back(0);
  return out;
}

struct Reply {
  uint8_t type = 0, seq = 0;
  std::vector<uint8_t> body;  // the code byte first
};

// Collects bytes; yields each frame that decodes and checks.
class Receiver {
 public:
  std::optional<Reply> Feed(uint8_t byte) {
    if (byte != 0) {
      buffer_.push_back(byte);
      return std::nullopt;
    }
    std::vector<uint8_t> in;
    in.swap(buffer_);
    std::vector<uint8_t> out;
    for (size_t i = 0; i < in.size();) {
      const uint8_t code = in[i++];
      if (code == 0) return std::nullopt;
      for (uint8_t k = 1; k < code; ++k) {
        if (i >= in.size()) return std::nullopt;
        out.push_back(in[i++]);
      }
      if (code != 0xFF && i < in.size()) out.push_back(0);
    }
    if (out.size() < 6) return std::nullopt;
    const std::vector<uint8_t> covered(out.begin(), out.end() - 4);
    uint32_t crc = 0;
    for (int i = 0; i < 4; ++i) crc |= static_cast<uint32_t>(out[out.size() - 4 + i]) << (8 * i);
    if (crc != Crc32(covered)) return std::nullopt;
    Reply r;
    r.type = out[0];
    r.seq = out[1];
    r.body.assign(out.begin() + 2, out.end() - 4);
    return r;
  }

 private:
  std::vector<uint8_t> buffer_;
};

inline void PutF32(std::vector<uint8_t>* out, float v) {
  uint32_t bits;
  static_assert(sizeof bits == sizeof v);
  __builtin_memcpy(&bits, &v, 4);
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<uint8_t>(bits >> (8 * i)));
}

}  // namespace stemcut::wire
