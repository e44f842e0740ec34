// Numbered reply codes, in one table that host tools read too: every reply
// on the serial link starts with one (link.h), and the controller's own
// calls that can refuse (Controller::Apply, SetParams, LoadTargets) return
// one, so a refusal carries the same reason wherever it is seen. A code's
// number never changes meaning; new codes are added at the end.
#pragma once

#include <cstdint>

namespace stemcut::controller {

#define STEMCUT_REPLIES(X)                                                                     \
  X(0, kOk, "ok")                                                                              \
  X(1, kBadFrame, "frame is not valid COBS or too long")                                       \
  X(2, kBadCrc, "frame CRC does not match")                                                    \
  X(3, kUnknownCommand, "unknown command")                                                     \
  X(4, kBadLength, "command body has the wrong length")                                        \
  X(5, kBusy, "not allowed during a cycle or homing")                                          \
  X(6, kParamsRejected, "parameter blob rejected (reason, field and rule follow)")             \
  X(7, kStoreFailed, "flash write failed; the previous parameters remain")                     \
  X(8, kTooManyTargets, "more targets than the controller holds")                              \
  X(9, kTargetOutOfTravel, "a target's cycle would leave the gantry's travel")                 \
  X(10, kNotNow, "not allowed in the current state (home: idle or not homed; start: idle)")    \
  X(11, kNoTargets, "no complete target list is loaded")                                       \
  X(12, kInterlockOpen, "the interlock or e-stop chain is open")                               \
  X(13, kStopTakesPrecedence, "a stop was taken in this tick; nothing else is until the next") \
  X(14, kTargetsOutOfOrder, "target chunk does not continue the list being loaded")

enum class Reply : uint8_t {
#define STEMCUT_REPLY_ENUM(number, name, text) name = number,
  STEMCUT_REPLIES(STEMCUT_REPLY_ENUM)
#undef STEMCUT_REPLY_ENUM
};

// The reply's text; "unknown reply" for numbers not in the table.
const char* ToString(Reply reply);

}  // namespace stemcut::controller
