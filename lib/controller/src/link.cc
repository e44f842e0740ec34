#include "stemcut/controller/link.h"

#include <cstring>

#include "stemcut/controller/param_store.h"
#include "stemcut/params/byte_order.h"
#include "stemcut/params/crc32.h"

namespace stemcut::controller {

const char* ToString(Reply reply) {
  switch (reply) {
#define STEMCUT_REPLY_TEXT(number, name, text) \
  case Reply::name:                            \
    return text;
    STEMCUT_REPLIES(STEMCUT_REPLY_TEXT)
#undef STEMCUT_REPLY_TEXT
  }
  return "unknown reply";
}

size_t CobsEncode(const uint8_t* in, size_t n, uint8_t* out) {
  size_t code_at = 0, o = 1;
  uint8_t code = 1;
  for (size_t i = 0; i < n; ++i) {
    if (in[i] == 0) {
      out[code_at] = code;
      code_at = o++;
      code = 1;
    } else {
      out[o++] = in[i];
      if (++code == 0xFF) {
        out[code_at] = code;
        code_at = o++;
        code = 1;
      }
    }
  }
  out[code_at] = code;
  return o;
}

bool CobsDecode(const uint8_t* in, size_t n, uint8_t* out, size_t capacity, size_t* written) {
  size_t i = 0, o = 0;
  while (i < n) {
    const uint8_t code = in[i++];
    if (code == 0) return false;
    for (uint8_t k = 1; k < code; ++k) {
      if (i >= n || in[i] == 0 || o >= capacity) return false;
      out[o++] = in[i++];
    }
    if (code != 0xFF && i < n) {
      if (o >= capacity) return false;
      out[o++] = 0;
    }
  }
  *written = o;
  return true;
}

size_t EncodeFrame(const Message& m, uint8_t* out) {
  uint8_t payload[kMaxPayload];
  const size_t length = m.length <= kMaxBody ? m.length : kMaxBody;
  payload[0] = m.type;
  payload[1] = m.seq;
  std::memcpy(payload + 2, m.body, length);
  params::PutU32(payload + 2 + length, params::Crc32(payload, 2 + length));
  const size_t n = CobsEncode(payload, 2 + length + 4, out);
  out[n] = 0;
  return n + 1;
}

FrameDecoder::Result FrameDecoder::Feed(uint8_t byte, Message* message, Reply* error) {
  if (byte != 0) {
    if (size_ < sizeof buffer_) buffer_[size_++] = byte;
    else overflow_ = true;
    return Result::kNone;
  }
  const size_t size = size_;
  const bool overflow = overflow_;
  size_ = 0;
  overflow_ = false;
  if (size == 0) return Result::kNone;  // an empty frame: idle line or resync
  uint8_t payload[kMaxPayload];
  size_t n = 0;
  if (overflow || !CobsDecode(buffer_, size, payload, sizeof payload, &n) || n < 6) {
    *error = Reply::kBadFrame;
    return Result::kError;
  }
  if (params::Crc32(payload, n - 4) != params::GetU32(payload + n - 4)) {
    *error = Reply::kBadCrc;
    return Result::kError;
  }
  message->type = payload[0];
  message->seq = payload[1];
  message->length = n - 6;
  std::memcpy(message->body, payload + 2, message->length);
  return Result::kMessage;
}

namespace {

float GetF32(const uint8_t* p) {
  const uint32_t bits = params::GetU32(p);
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

}  // namespace

Message HandleMessage(const Message& m, Controller& controller, Flash& flash, Command* command) {
  Message r;
  r.type = static_cast<uint8_t>(0x80 | m.type);
  r.seq = m.seq;
  r.length = 1;
  Reply code = Reply::kOk;
  *command = Command::kNone;
  const bool empty = m.length == 0;
  switch (static_cast<MessageType>(m.type)) {
    case MessageType::kPing:
      if (!empty) code = Reply::kBadLength;
      break;
    case MessageType::kReadParams: {
      size_t written = 0;
      if (!empty) code = Reply::kBadLength;
      else if (params::Encode(controller.params(), r.body + 1, kMaxBody - 1, &written).status != params::Status::kOk) {
        code = Reply::kParamsRejected;
      } else {
        r.length = 1 + written;
      }
      break;
    }
    case MessageType::kWriteParams: {
      params::ParamSet set;
      if (params::Decode(m.body, m.length, &set).status != params::Status::kOk) {
        code = Reply::kParamsRejected;
      } else if (controller.status().state != State::kIdle && controller.status().state != State::kAlarm) {
        code = Reply::kBusy;
      } else if (!SaveParams(flash, set)) {
        code = Reply::kStoreFailed;
      } else if (!controller.SetParams(set)) {
        code = Reply::kBusy;
      }
      break;
    }
    case MessageType::kLoadTargets: {
      const size_t n = m.length ? m.body[0] : 0;
      if (m.length == 0 || m.length != 1 + 16 * n) {
        code = Reply::kBadLength;
      } else if (n > config::kMaxTargets) {
        code = Reply::kTooManyTargets;
      } else {
        Target targets[config::kMaxTargets];
        for (size_t i = 0; i < n; ++i) {
          const uint8_t* p = m.body + 1 + 16 * i;
          targets[i] = Target{GetF32(p), GetF32(p + 4), GetF32(p + 8), GetF32(p + 12)};
        }
        bool in_travel = true;
        for (size_t i = 0; i < n; ++i) in_travel = in_travel && TargetInTravel(targets[i], controller.params());
        if (!in_travel) code = Reply::kTargetOutOfTravel;
        else if (!controller.SetTargets(targets, static_cast<uint32_t>(n))) code = Reply::kBusy;
      }
      break;
    }
    case MessageType::kHome:
    case MessageType::kStart:
    case MessageType::kStop:
    case MessageType::kReset: {
      if (!empty) {
        code = Reply::kBadLength;
        break;
      }
      const MessageType t = static_cast<MessageType>(m.type);
      *command = t == MessageType::kHome    ? Command::kHome
                 : t == MessageType::kStart ? Command::kStart
                 : t == MessageType::kStop  ? Command::kStop
                                            : Command::kReset;
      break;
    }
    case MessageType::kStatus: {
      if (!empty) {
        code = Reply::kBadLength;
        break;
      }
      const Status& s = controller.status();
      r.body[1] = static_cast<uint8_t>(s.state);
      r.body[2] = static_cast<uint8_t>(s.alarm);
      r.body[3] = static_cast<uint8_t>(s.target);
      r.body[4] = static_cast<uint8_t>(s.targets);
      r.body[5] = static_cast<uint8_t>(s.harvested);
      params::PutU32(r.body + 6, s.last_on_time_ms);
      r.body[10] = s.params_fault ? 1 : 0;
      r.length = 11;
      break;
    }
    default:
      code = Reply::kUnknownCommand;
  }
  r.body[0] = static_cast<uint8_t>(code);
  if (code != Reply::kOk) r.length = 1;
  return r;
}

}  // namespace stemcut::controller
