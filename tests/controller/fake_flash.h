// A NOR flash in RAM for the controller tests.
#pragma once

#include <cstring>
#include <vector>

#include "stemcut/controller/flash.h"

namespace stemcut::controller {

// NOR flash in RAM with a power budget: every byte erased or programmed uses
// one unit; at zero the power is gone and nothing more changes.
class FakeFlash final : public Flash {
 public:
  FakeFlash() : bytes_(4 * kSector, 0xFF) {}
  size_t size() const override { return bytes_.size(); }
  size_t sector_size() const override { return kSector; }
  bool Read(size_t offset, uint8_t* out, size_t count) override {
    if (offset + count > bytes_.size()) return false;
    std::memcpy(out, bytes_.data() + offset, count);
    return true;
  }
  bool Write(size_t offset, const uint8_t* data, size_t count) override {
    if (offset + count > bytes_.size()) return false;
    for (size_t i = 0; i < count; ++i) {
      if (!Spend()) return false;
      bytes_[offset + i] &= data[i];  // programming only clears bits
    }
    return true;
  }
  bool Erase(size_t offset) override {
    if (offset % kSector || offset + kSector > bytes_.size()) return false;
    for (size_t i = 0; i < kSector; ++i) {
      if (!Spend()) return false;
      bytes_[offset + i] = 0xFF;
    }
    return true;
  }
  void SetBudget(long long units) { budget_ = units; }
  long long used() const { return used_; }
  std::vector<uint8_t>& bytes() { return bytes_; }

  static constexpr size_t kSector = 256;

 private:
  bool Spend() {
    if (budget_ == 0) return false;
    if (budget_ > 0) --budget_;
    ++used_;
    return true;
  }
  std::vector<uint8_t> bytes_;
  long long budget_ = -1;  // -1 = unlimited
  long long used_ = 0;
};

}  // namespace stemcut::controller
