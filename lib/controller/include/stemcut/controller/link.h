// The serial link between a host and the controller.
//
// Frame on the wire: COBS(payload) 0x00. The payload is
//   type (1) | seq (1) | body (0..kMaxBody) | CRC-32 of type..body (4, little-endian)
// COBS removes every 0x00 from the payload, so 0x00 always ends a frame and a
// receiver that joins mid-stream resynchronises at the next one. Commands have
// a type below 0x80; the reply to a command has type 0x80 | command, the same
// seq, and a body whose first byte is a Reply code from the table below.
//
// Commands and their bodies:
//   kPing          -                         reply: -
//   kReadParams    -                         reply: the params blob
//   kWriteParams   a params blob             reply: - (stored in flash and in use)
//   kLoadTargets   n (1), n × 4 float32 LE   reply: -
//   kHome, kStart, kStop, kReset  -          reply: - (acted on at the next tick)
//   kStatus        -                         reply: state, alarm, target, targets,
//                                                   harvested (1 each), last on-time ms (4),
//                                                   params fault (1: on compiled-in defaults)
// Freestanding, no heap: fixed buffers.
#pragma once

#include <cstddef>
#include <cstdint>

#include "stemcut/controller/controller.h"
#include "stemcut/controller/flash.h"

namespace stemcut::controller {

inline constexpr size_t kMaxBody = 160;
inline constexpr size_t kMaxPayload = 2 + kMaxBody + 4;
inline constexpr size_t kMaxFrame = kMaxPayload + kMaxPayload / 254 + 2;  // COBS overhead + delimiter

enum class MessageType : uint8_t {
  kPing = 0x01, kReadParams = 0x02, kWriteParams = 0x03, kLoadTargets = 0x04,
  kHome = 0x05, kStart = 0x06, kStop = 0x07, kStatus = 0x08, kReset = 0x09,
};

#define STEMCUT_REPLIES(X)                                                  \
  X(0, kOk, "ok")                                                           \
  X(1, kBadFrame, "frame is not valid COBS or too long")                   \
  X(2, kBadCrc, "frame CRC does not match")                                 \
  X(3, kUnknownCommand, "unknown command")                                  \
  X(4, kBadLength, "command body has the wrong length")                     \
  X(5, kBusy, "not allowed during a cycle")                                 \
  X(6, kParamsRejected, "parameter blob rejected (magic, version, CRC or range)") \
  X(7, kStoreFailed, "flash write failed; the previous parameters remain")  \
  X(8, kTooManyTargets, "more targets than the controller holds")          \
  X(9, kTargetOutOfTravel, "a target's cycle would leave the gantry's travel")

enum class Reply : uint8_t {
#define STEMCUT_REPLY_ENUM(number, name, text) name = number,
  STEMCUT_REPLIES(STEMCUT_REPLY_ENUM)
#undef STEMCUT_REPLY_ENUM
};
const char* ToString(Reply reply);

struct Message {
  uint8_t type = 0;
  uint8_t seq = 0;
  uint8_t body[kMaxBody] = {};
  size_t length = 0;  // of body
};

// COBS. Encode writes at most n + n/254 + 1 bytes (no delimiter); Decode
// returns false on malformed input or when `capacity` is too small.
size_t CobsEncode(const uint8_t* in, size_t n, uint8_t* out);
bool CobsDecode(const uint8_t* in, size_t n, uint8_t* out, size_t capacity, size_t* written);

// A whole frame (COBS + delimiter) for a message; returns its length.
size_t EncodeFrame(const Message& m, uint8_t* out);

// Byte-at-a-time frame receiver.
class FrameDecoder {
 public:
  enum class Result { kNone, kMessage, kError };
  // Feeds one byte. kMessage: *message holds a checked message. kError:
  // *error says why a frame was dropped.
  Result Feed(uint8_t byte, Message* message, Reply* error);

 private:
  uint8_t buffer_[kMaxFrame] = {};
  size_t size_ = 0;
  bool overflow_ = false;
};

// Executes a message against the controller and the parameter store and
// builds the reply. Commands that drive the cycle (home, start, stop, reset)
// are handed back in *command for the next tick.
Message HandleMessage(const Message& m, Controller& controller, Flash& flash, Command* command);

}  // namespace stemcut::controller
