// The controller on its hardware: boot (parameters from flash, outputs safe),
// then one Step() per control tick: serve the serial link, read the inputs,
// tick the state machine, drive the outputs, laser first.
//
// The firmware's main loop, the host simulator and the tests all run this;
// only the Hal differs. No heap.
#pragma once

#include <cstdint>

#include "stemcut/controller/controller.h"
#include "stemcut/controller/hal.h"
#include "stemcut/controller/link.h"
#include "stemcut/controller/param_store.h"

namespace stemcut::controller {

// Reply type for a frame that could not be read (bad COBS, bad CRC, too
// long): its seq is unknown, so it goes out as seq 0 with the Reply code.
inline constexpr uint8_t kFrameErrorReply = 0x80;

class Machine {
 public:
  Machine(Hal& hal, const Options& options = {});

  // Laser off, trapper open, lens stopped; parameters from flash (or the
  // compiled-in defaults, with boot_params().fault set).
  void Boot();
  // One control tick.
  void Step();
  // A command for the next tick, as from a front-panel button.
  void Queue(Command command) { pending_ = command; }

  const Controller& controller() const { return controller_; }
  Controller& controller() { return controller_; }
  const LoadResult& boot_params() const { return boot_; }
  const Outputs& last_outputs() const { return last_; }
  // Frames received and rejected (bad COBS or CRC) since boot.
  uint32_t frames_ok() const { return frames_ok_; }
  uint32_t frames_rejected() const { return frames_rejected_; }

 private:
  void ServeLink();

  Hal& hal_;
  Controller controller_;
  FrameDecoder decoder_;
  LoadResult boot_;
  Outputs last_;
  Command pending_ = Command::kNone;
  uint32_t frames_ok_ = 0;
  uint32_t frames_rejected_ = 0;
};

}  // namespace stemcut::controller
