// The hardware the controller drives, as an interface passed in: the same
// Machine runs on the MCU (a board HAL over registers), in the host
// simulator and in tests (a HAL over the plant model). Freestanding.
#pragma once

#include <cstddef>
#include <cstdint>

#include "stemcut/controller/flash.h"

namespace stemcut::controller {

// Digital inputs, as logical levels (the HAL hides each pin's polarity).
enum class Pin : uint8_t {
  kInterlockOk,  // e-stop chain and door closed (open circuit reads not ok)
  kBeam0Broken,  // photo-interrupters under the groove; a dead emitter
  kBeam1Broken,  //   or a cut wire reads broken, so it fails safe
  kBeam2Broken,
  kLensSwitch,        // lens stage at its limit switch
  kGantryInPosition,  // the axis drives report the last target reached
};

class Hal {
 public:
  virtual uint32_t NowMs() = 0;  // monotonic clock, ms (wraps after 49 days)
  virtual bool ReadPin(Pin pin) = 0;
  virtual void SetLaser(bool on) = 0;  // laser enable output
  // Lens stage stepper: step rate in steps/s, the sign gives the direction
  // pin (negative toward the switch); the step timer makes the pulses.
  virtual void SetLensStepRate(int32_t steps_per_s) = 0;
  virtual void SetServoAngle(float deg) = 0;  // trapper servo PWM
  // The gantry's closed-loop axis drives: a new target, x, y, z in mm.
  virtual void MoveGantry(const float target_mm[3]) = 0;
  // UART: the next received byte, or -1 when none is waiting.
  virtual int UartRead() = 0;
  // Hands bytes to the UART without waiting: returns how many it took (the
  // rest stay with the caller for a later tick).
  virtual size_t UartWrite(const uint8_t* data, size_t count) = 0;
  virtual Flash& flash() = 0;

 protected:
  ~Hal() = default;
};

}  // namespace stemcut::controller
