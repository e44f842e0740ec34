// A fixed-capacity text line for reports over a UART, without printf (which
// would cost the firmware ~30 KB of flash). Freestanding; the host simulator
// prints its firmware-format report with the same code.
#pragma once

#include <cstddef>
#include <cstdint>

namespace stemcut::controller {

class TextLine {
 public:
  static constexpr size_t kCapacity = 160;  // longer text is cut off

  TextLine& Text(const char* text);
  TextLine& U32(uint32_t value);
  // Milliseconds as seconds with three decimals: 5504 -> "5.504".
  TextLine& Ms(uint32_t ms);

  const char* c_str() const { return buffer_; }
  size_t size() const { return size_; }
  void Clear();

 private:
  char buffer_[kCapacity + 1] = {};
  size_t size_ = 0;
};

}  // namespace stemcut::controller
