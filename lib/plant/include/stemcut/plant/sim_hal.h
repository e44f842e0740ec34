// The controller's Hal over the plant model: a simulated clock advanced one
// tick at a time, NOR flash in RAM, and the UART as two byte queues (the
// host side writes commands in and reads replies out). Freestanding.
#pragma once

#include <cstddef>
#include <cstdint>

#include "stemcut/controller/flash.h"
#include "stemcut/controller/hal.h"
#include "stemcut/plant/plant.h"

namespace stemcut::plant {

// NOR flash in caller-provided RAM: erase sets a sector to 0xFF, programming
// only clears bits, as on the part.
class RamFlash final : public controller::Flash {
 public:
  RamFlash(uint8_t* storage, size_t size, size_t sector_size);
  size_t size() const override { return size_; }
  size_t sector_size() const override { return sector_; }
  bool Read(size_t offset, uint8_t* out, size_t count) override;
  bool Write(size_t offset, const uint8_t* data, size_t count) override;
  bool Erase(size_t offset) override;
  // The bytes as stored, and how many writes and erases changed them so far.
  const uint8_t* bytes() const { return bytes_; }
  uint32_t changes() const { return changes_; }

 private:
  uint8_t* bytes_;
  size_t size_, sector_;
  uint32_t changes_ = 0;
};

// A fixed-capacity byte queue; a push to a full queue drops the byte.
class ByteQueue {
 public:
  static constexpr size_t kCapacity = 1024;
  bool Push(uint8_t b);
  int Pop();  // -1 when empty
  size_t size() const { return count_; }

 private:
  uint8_t bytes_[kCapacity] = {};
  size_t head_ = 0, count_ = 0;
};

class SimHal final : public controller::Hal {
 public:
  SimHal(Plant& plant, controller::Flash& flash) : plant_(plant), flash_(flash) {}

  // Advances the plant and the clock by one control tick.
  void AdvanceTick();

  uint32_t NowMs() override { return now_ms_; }
  bool ReadPin(controller::Pin pin) override { return plant_.ReadPin(pin); }
  void SetLaser(bool on) override { plant_.SetLaser(on); }
  void SetLensStepRate(int32_t steps_per_s) override { plant_.SetLensStepRate(steps_per_s); }
  void SetServoAngle(float deg) override { plant_.SetServoAngle(deg); }
  void MoveGantry(const float target_mm[3]) override { plant_.MoveGantry(target_mm); }
  int UartRead() override { return rx_.Pop(); }
  size_t UartWrite(const uint8_t* data, size_t count) override;
  // The UART's line rate as bytes it takes per tick (0: no limit, only the
  // queue's room); 115200 baud 8N1 moves 11.52 bytes per ms.
  void set_uart_bytes_per_tick(size_t n) { uart_bytes_per_tick_ = n; }
  controller::Flash& flash() override { return flash_; }

  ByteQueue& to_controller() { return rx_; }
  ByteQueue& from_controller() { return tx_; }

 private:
  Plant& plant_;
  controller::Flash& flash_;
  uint32_t now_ms_ = 0;
  ByteQueue rx_, tx_;
  size_t uart_bytes_per_tick_ = 0;
  size_t uart_sent_this_tick_ = 0;
};

}  // namespace stemcut::plant
