// The input readers' fuzz target (parsers_fuzz.cc): the first byte of an
// input, modulo kReaders, chooses the reader.
#pragma once

#include <cstddef>
#include <cstdint>

namespace stemcut::fuzz {
inline constexpr int kReaders = 16;
}  // namespace stemcut::fuzz

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);
