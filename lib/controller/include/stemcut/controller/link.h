// The serial link between a host and the controller.
//
// Frame on the wire: COBS(payload) 0x00. The payload is
//   type (1) | seq (1) | body (0..kMaxBody) | CRC-32 of type..body (4, little-endian)
// COBS removes every 0x00 from the payload, so 0x00 always ends a frame and a
// receiver that joins mid-stream resynchronises at the next one. Commands have
// a type in [0x01, 0x7F]; the reply to a command has type 0x80 | command, the
// same seq, and a body whose first byte is a Reply code (replies.h). A frame
// that cannot be read, or whose type is 0 or ≥ 0x80, is answered with type
// kErrorReply (0x80): seq 0 and [code] for an unreadable frame (its seq is
// unknown), or its own seq and [kUnknownCommand, type].
//
// Commands and their bodies (multi-byte numbers little-endian):
//   kPing          -                        reply: protocol version (1), kMaxTargets (1), kMaxBody (1)
//   kReadParams    -                        reply: the params blob in use
//   kWriteParams   a params blob            reply: - (checked, stored in flash, in use); refused with
//                                             kParamsRejected + params::BlobStatus (1), field index (1),
//                                             rule (1) (0xFF: none), or kBusy / kTargetOutOfTravel /
//                                             kStoreFailed. Every check runs before the store: a refusal
//                                             other than kStoreFailed leaves the flash untouched.
//   kLoadTargets   total (1), index (1), n (1), n × 4 float32 (x, y, z_bottom, z_top, mm)
//                                           reply: total, loaded so far (1 each). A list of `total`
//                                             targets in chunks of at most kMaxTargetsPerFrame;
//                                             index 0 begins a new list, later chunks continue it.
//                                             total 0 clears the list.
//   kHome, kStart, kStop, kReset  -          reply: - (taken now: its effect is in this tick's outputs),
//                                             or the refusal: kNotNow, kNoTargets, kInterlockOpen,
//                                             kStopTakesPrecedence (a stop came earlier in the same tick)
//   kStatus        -                        reply: state, alarm, target, targets, harvested (1 each),
//                                             last on-time ms (4), params fault (1: on compiled-in defaults),
//                                             uptime ms (4: since power-up)
//
// Flow control: the controller answers every request, in order, and sends at
// most a FIFO's worth of bytes per tick (its transmit ring drains at the line
// rate); it reads a request only when its ring can hold the largest reply, so
// a host that pipelines more requests than kLinkWindow waits for the replies.
// Freestanding, no heap: fixed buffers.
#pragma once

#include <cstddef>
#include <cstdint>

#include "stemcut/controller/config.h"
#include "stemcut/controller/controller.h"
#include "stemcut/controller/flash.h"
#include "stemcut/controller/replies.h"
#include "stemcut/params/schema.h"

namespace stemcut::controller {

inline constexpr uint8_t kProtocolVersion = 2;
inline constexpr size_t kMaxBody = 160;
inline constexpr size_t kMaxPayload = 2 + kMaxBody + 4;
inline constexpr size_t kMaxFrame =
    kMaxPayload + kMaxPayload / 254 + 2;  // COBS overhead + delimiter
inline constexpr size_t kTargetBytes = 16;
inline constexpr size_t kTargetsHeader = 3;  // total, index, n
inline constexpr size_t kMaxTargetsPerFrame = (kMaxBody - kTargetsHeader) / kTargetBytes;
// Requests a host may have in flight before it waits for a reply.
inline constexpr size_t kLinkWindow = 2;
inline constexpr uint8_t kErrorReply = 0x80;

static_assert(kMaxBody >= 1 + params::kMaxBlobSize,
              "a frame carries the largest parameter blob and its code");
static_assert(kMaxTargetsPerFrame >= 1, "a frame carries at least one target");
static_assert(config::kMaxTargets <= 255, "target counts and indices are one byte on the wire");
static_assert(kMaxBody <= 255, "kMaxBody is sent in one byte (ping)");

// The commands, with their wire numbers: a number never changes meaning.
#define STEMCUT_MESSAGES(X)             \
  X(0x01, kPing, "ping")                \
  X(0x02, kReadParams, "read_params")   \
  X(0x03, kWriteParams, "write_params") \
  X(0x04, kLoadTargets, "load_targets") \
  X(0x05, kHome, "home")                \
  X(0x06, kStart, "start")              \
  X(0x07, kStop, "stop")                \
  X(0x08, kStatus, "status")            \
  X(0x09, kReset, "reset")

enum class MessageType : uint8_t {
#define STEMCUT_MESSAGE_ENUM(number, name, text) name = number,
  STEMCUT_MESSAGES(STEMCUT_MESSAGE_ENUM)
#undef STEMCUT_MESSAGE_ENUM
};
#define STEMCUT_MESSAGE_BELOW_REPLY_BIT(number, name, text) \
  static_assert((number) > 0 && (number) < 0x80, "command types lie in [0x01, 0x7F]");
STEMCUT_MESSAGES(STEMCUT_MESSAGE_BELOW_REPLY_BIT)
#undef STEMCUT_MESSAGE_BELOW_REPLY_BIT
// The command's name; nullptr for a type not in the table.
const char* ToString(MessageType type);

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

// What a message is handled against, besides the controller and its flash.
struct LinkContext {
  uint32_t now_ms = 0;
  bool interlock_ok = false;  // this tick's input, for home and start
  bool stop_taken =
      false;  // a stop was taken earlier in this tick (in: refuse commands; out: set by a stop)
};

// Executes a message against the controller and the parameter store and
// builds the reply. Commands are applied at once (Controller::Apply).
Message HandleMessage(const Message& m, Controller& controller, Flash& flash, LinkContext* context);

}  // namespace stemcut::controller
