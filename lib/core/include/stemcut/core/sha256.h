// SHA-256 digests (OpenSSL) for provenance: of files read and settings used.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace stemcut {

using Sha256Digest = std::array<uint8_t, 32>;

Sha256Digest Sha256(std::string_view bytes);
// Digest of a file's bytes; throws InputError when it cannot be read.
Sha256Digest Sha256File(const std::string& path);
// Lower-case hex.
std::string ToHex(const uint8_t* data, size_t size);
inline std::string ToHex(const Sha256Digest& d) {
  return ToHex(d.data(), d.size());
}

}  // namespace stemcut
