// The controller's Hal on the LM3S6965 board: GPIO pins, the PWM servo, the
// step generators for the lens stage and the gantry drives, the UART link
// and the internal flash for the parameter store.
//
// Pin map (inputs pulled so that a cut wire reads the safe way):
//   PB0  in   interlock ok       high = e-stop chain and door closed (pull-down: open reads not ok)
//   PB1-3 in  beams 0-2 broken   high = broken (pull-up: a dead receiver or cut wire reads broken)
//   PB4  in   lens switch        high = pressed (pull-down: a dead switch reads open → homing alarm)
//   PB5  in   gantry in position high = every drive reports in position (pull-down)
//   PC4  out  laser enable       high = on; the board needs a pull-down (firmware is not yet running at power-up)
//   PC5, PC6 out  lens step, dir
//   PD0-2 out gantry step x, y, z;  PD3-5 out  gantry dir x, y, z
//   PF0  PWM0 trapper servo, 50 Hz, 1.0-2.0 ms for 0-180°
//   UART0 (PA0/PA1) the serial link, 115200 8N1
#pragma once

#include <cstdint>

#include "stemcut/controller/flash.h"
#include "stemcut/controller/hal.h"

namespace stemcut::firmware {

// The last two 1 KiB pages of the internal flash, through the flash controller.
class InternalFlash final : public controller::Flash {
 public:
  size_t size() const override { return 2 * 1024; }
  size_t sector_size() const override { return 1024; }
  bool Read(size_t offset, uint8_t* out, size_t count) override;
  bool Write(size_t offset, const uint8_t* data, size_t count) override;
  bool Erase(size_t offset) override;
};

class BoardHal final : public controller::Hal {
 public:
  // Laser pin low before anything else; then GPIO, PWM, step timer, watchdog.
  void Init();
  uint32_t NowMs() override;
  bool ReadPin(controller::Pin pin) override;
  void SetLaser(bool on) override;
  void SetLensStepRate(int32_t steps_per_s) override;
  void SetServoAngle(float deg) override;
  void MoveGantry(const float target_mm[3]) override;
  int UartRead() override;
  size_t UartWrite(const uint8_t* data, size_t count) override;
  controller::Flash& flash() override { return flash_; }

  // Once per tick after the controller's step: the gantry's motion profile
  // into step rates, and the watchdog fed (only here, once per loop).
  void UpdateMotionAndFeedWatchdog();

 private:
  InternalFlash flash_;
  float target_mm_[3] = {};
  float profile_mm_[3] = {};
  float velocity_mm_s_[3] = {};
};

// Laser enable low, straight at the register (for fault handlers).
void BoardLaserOff();

}  // namespace stemcut::firmware
