#include "stemcut/controller/link.h"

#include <cstring>

#include "stemcut/controller/param_store.h"
#include "stemcut/params/byte_order.h"
#include "stemcut/params/code_table.h"
#include "stemcut/params/crc32.h"

namespace stemcut::controller {

const char* ToString(MessageType type) {
  static constexpr CodeText kTexts[] = {STEMCUT_MESSAGES(STEMCUT_CODE_TEXT)};
  return LookUpCode(kTexts, static_cast<uint8_t>(type), nullptr);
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
    if (size_ < sizeof buffer_)
      buffer_[size_++] = byte;
    else
      overflow_ = true;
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

namespace {

Command CommandOf(MessageType t) {
  switch (t) {
    case MessageType::kHome:
      return Command::kHome;
    case MessageType::kStart:
      return Command::kStart;
    case MessageType::kStop:
      return Command::kStop;
    case MessageType::kReset:
      return Command::kReset;
    default:
      return Command::kNone;
  }
}

}  // namespace

Message HandleMessage(const Message& m, Controller& controller, Flash& flash,
                      LinkContext* context) {
  Message r;
  r.seq = m.seq;
  r.length = 1;
  if (m.type == 0 || m.type >= 0x80 || ToString(static_cast<MessageType>(m.type)) == nullptr) {
    // Not a command: its reply type could collide with another reply's.
    r.type = m.type == 0 || m.type >= 0x80 ? kErrorReply : static_cast<uint8_t>(0x80 | m.type);
    r.body[0] = static_cast<uint8_t>(Reply::kUnknownCommand);
    r.body[1] = m.type;
    r.length = 2;
    return r;
  }
  r.type = static_cast<uint8_t>(0x80 | m.type);
  Reply code = Reply::kOk;
  const bool empty = m.length == 0;
  const MessageType type = static_cast<MessageType>(m.type);
  // After a stop in this tick, nothing that changes the machine is taken
  // until the next tick: only questions (ping, status, read params) are answered.
  const bool changes = type != MessageType::kPing && type != MessageType::kStatus &&
                       type != MessageType::kReadParams;
  if (context->stop_taken && changes && type != MessageType::kStop) {
    r.body[0] = static_cast<uint8_t>(Reply::kStopTakesPrecedence);
    return r;
  }
  switch (type) {
    case MessageType::kPing:
      if (!empty) {
        code = Reply::kBadLength;
        break;
      }
      r.body[1] = kProtocolVersion;
      r.body[2] = static_cast<uint8_t>(config::kMaxTargets);
      r.body[3] = static_cast<uint8_t>(kMaxBody);
      r.length = 4;
      break;
    case MessageType::kReadParams: {
      size_t written = 0;
      if (!empty)
        code = Reply::kBadLength;
      else if (!params::Encode(controller.params(), r.body + 1, kMaxBody - 1, &written).ok()) {
        code = Reply::kParamsRejected;
      } else {
        r.length = 1 + written;
      }
      break;
    }
    case MessageType::kWriteParams: {
      // Every check first (the blob, the state, the loaded targets against
      // the new offsets); only a set that passes them all reaches the flash.
      params::ParamSet set;
      params::Result why = params::Decode(m.body, m.length, &set);
      code = why.ok() ? controller.CheckParams(set, &why) : Reply::kParamsRejected;
      if (code == Reply::kParamsRejected) {
        r.body[1] = static_cast<uint8_t>(why.status);
        r.body[2] = params::FieldIndex(why.field);
        r.body[3] = why.rule;
        r.length = 4;
      } else if (code == Reply::kOk) {
        if (!SaveParams(flash, set))
          code = Reply::kStoreFailed;
        else
          code = controller.SetParams(set);  // cannot refuse now: CheckParams said yes
      }
      break;
    }
    case MessageType::kLoadTargets: {
      const size_t n = m.length >= kTargetsHeader ? m.body[2] : 0;
      if (m.length < kTargetsHeader || m.length != kTargetsHeader + kTargetBytes * n ||
          n > kMaxTargetsPerFrame) {
        code = Reply::kBadLength;
        break;
      }
      Target chunk[kMaxTargetsPerFrame];
      for (size_t i = 0; i < n; ++i) {
        const uint8_t* p = m.body + kTargetsHeader + kTargetBytes * i;
        chunk[i] = Target{GetF32(p), GetF32(p + 4), GetF32(p + 8), GetF32(p + 12)};
      }
      code = controller.LoadTargets(m.body[0], m.body[1], chunk, static_cast<uint32_t>(n));
      if (code == Reply::kOk) {
        r.body[1] = m.body[0];
        r.body[2] = static_cast<uint8_t>(m.body[1] + n);
        r.length = 3;
      }
      break;
    }
    case MessageType::kHome:
    case MessageType::kStart:
    case MessageType::kStop:
    case MessageType::kReset: {
      const Command command = CommandOf(type);
      if (!empty)
        code = Reply::kBadLength;
      else
        code = controller.Apply(command, context->now_ms, context->interlock_ok);
      if (command == Command::kStop && code == Reply::kOk) context->stop_taken = true;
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
      params::PutU32(r.body + 11,
                     context->now_ms);  // uptime: a host sees a reset as time going back
      r.length = 15;
      break;
    }
  }
  r.body[0] = static_cast<uint8_t>(code);
  if (code != Reply::kOk && code != Reply::kParamsRejected) r.length = 1;
  return r;
}

}  // namespace stemcut::controller
