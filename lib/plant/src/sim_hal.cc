#include "stemcut/plant/sim_hal.h"

#include <cstring>

namespace stemcut::plant {

RamFlash::RamFlash(uint8_t* storage, size_t size, size_t sector_size)
    : bytes_(storage), size_(size), sector_(sector_size) {
  std::memset(bytes_, 0xFF, size_);
}

bool RamFlash::Read(size_t offset, uint8_t* out, size_t count) {
  if (offset > size_ || count > size_ - offset) return false;
  std::memcpy(out, bytes_ + offset, count);
  return true;
}

bool RamFlash::Write(size_t offset, const uint8_t* data, size_t count) {
  if (offset > size_ || count > size_ - offset) return false;
  for (size_t i = 0; i < count; ++i) bytes_[offset + i] &= data[i];
  ++changes_;
  return true;
}

bool RamFlash::Erase(size_t offset) {
  if (offset % sector_ != 0 || offset >= size_ || sector_ > size_ - offset) return false;
  std::memset(bytes_ + offset, 0xFF, sector_);
  ++changes_;
  return true;
}

bool ByteQueue::Push(uint8_t b) {
  if (count_ == kCapacity) return false;
  bytes_[(head_ + count_) % kCapacity] = b;
  ++count_;
  return true;
}

int ByteQueue::Pop() {
  if (count_ == 0) return -1;
  const uint8_t b = bytes_[head_];
  head_ = (head_ + 1) % kCapacity;
  --count_;
  return b;
}

void SimHal::AdvanceTick() {
  plant_.Advance(static_cast<float>(controller::config::kTickMs) / 1000.0f);
  now_ms_ += controller::config::kTickMs;
  uart_sent_this_tick_ = 0;
}

size_t SimHal::UartWrite(const uint8_t* data, size_t count) {
  size_t taken = 0;
  while (taken < count &&
         (uart_bytes_per_tick_ == 0 || uart_sent_this_tick_ < uart_bytes_per_tick_) &&
         tx_.Push(data[taken])) {
    ++taken;
    ++uart_sent_this_tick_;
  }
  return taken;
}

}  // namespace stemcut::plant
