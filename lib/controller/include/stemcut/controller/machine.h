// The controller on its hardware: boot (parameters from flash, outputs safe),
// then one Step() per control tick:
//   1. read the inputs (clock, pins);
//   2. take the front panel's commands (Queue), then the serial link's
//      requests, each applied at once and answered;
//   3. tick the state machine;
//   4. drive the outputs, laser first;
//   5. hand the transmit ring's next bytes to the UART, as many as it takes
//      without waiting.
// Nothing in a tick waits for the UART: replies go into a transmit ring
// drained a FIFO's worth per tick, and a request is read only when the ring
// can hold its reply (the link's flow control, link.h).
//
// The firmware's main loop, the host simulator and the tests all run this;
// only the Hal differs. No heap.
#pragma once

#include <cstddef>
#include <cstdint>

#include "stemcut/controller/controller.h"
#include "stemcut/controller/hal.h"
#include "stemcut/controller/link.h"
#include "stemcut/controller/param_store.h"

namespace stemcut::controller {

// Reply type for a frame that could not be read (bad COBS, bad CRC, too
// long): its seq is unknown, so it goes out as seq 0 with the Reply code.
inline constexpr uint8_t kFrameErrorReply = kErrorReply;

// Bytes waiting to go out on the UART: a fixed ring.
class TxRing {
 public:
  static constexpr size_t kCapacity = 512;
  size_t free() const { return kCapacity - count_; }
  size_t size() const { return count_; }
  // Appends all of data, or nothing (false) when it does not fit.
  bool Push(const uint8_t* data, size_t n);
  // The longest run of waiting bytes that is contiguous in memory.
  const uint8_t* Front(size_t* n) const;
  void Pop(size_t n);

 private:
  uint8_t bytes_[kCapacity] = {};
  size_t head_ = 0, count_ = 0;
};
static_assert(TxRing::kCapacity >= (kLinkWindow + 1) * kMaxFrame,
              "the ring holds a window of replies and one more");

class Machine {
 public:
  Machine(Hal& hal, const Options& options = {});

  // Laser off, trapper open, lens stopped; parameters from flash (or the
  // compiled-in defaults, with boot_params().fault set).
  void Boot();
  // One control tick.
  void Step();
  // A command from the front panel, applied at the next Step(), before the
  // link's. A stop is latched and can always be queued; it takes precedence
  // over every other command queued for the same tick, which is then
  // dropped (counted in panel_commands_dropped()). Other commands wait in a
  // queue of kPanelQueue; false when it is full.
  bool Queue(Command command);

  const Controller& controller() const { return controller_; }
  Controller& controller() { return controller_; }
  const LoadResult& boot_params() const { return boot_; }
  const Outputs& last_outputs() const { return last_; }
  // Frames received and rejected (bad COBS or CRC) since boot.
  uint32_t frames_ok() const { return frames_ok_; }
  uint32_t frames_rejected() const { return frames_rejected_; }
  uint32_t panel_commands_dropped() const { return panel_dropped_; }
  // Bytes waiting in the transmit ring.
  size_t tx_pending() const { return tx_.size(); }

  static constexpr size_t kPanelQueue = 4;

 private:
  Inputs ReadInputs();
  void TakePanelCommands(const Inputs& in, LinkContext* link);
  void ServeLink(LinkContext* link);
  void Send(const Message& reply);
  void DrainTx();

  Hal& hal_;
  Controller controller_;
  FrameDecoder decoder_;
  Message received_;  // the frame the decoder completed last
  LoadResult boot_;
  Outputs last_;
  TxRing tx_;
  bool panel_stop_ = false;
  Command panel_[kPanelQueue] = {};
  size_t panel_count_ = 0;
  uint32_t panel_dropped_ = 0;
  uint32_t frames_ok_ = 0;
  uint32_t frames_rejected_ = 0;
};

}  // namespace stemcut::controller
