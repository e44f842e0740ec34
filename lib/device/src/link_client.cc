#include "stemcut/device/link_client.h"

#include <algorithm>
#include <chrono>
#include <cstring>

#include "stemcut/core/sha256.h"
#include "stemcut/params/byte_order.h"

namespace stemcut::device {

using controller::Message;
using controller::MessageType;

bool LinkOptions::Validate(std::string* error) const {
  if (timeout_ms < 1 || timeout_ms > 60000) {
    *error = "timeout-ms: expected 1 to 60000 ms, got " + std::to_string(timeout_ms);
    return false;
  }
  if (attempts < 1 || attempts > 10) {
    *error = "attempts: expected 1 to 10, got " + std::to_string(attempts);
    return false;
  }
  return true;
}

LinkClient::LinkClient(Transport& transport, const LinkOptions& options)
    : transport_(transport), options_(options) {}

Reply LinkClient::Request(MessageType type, const std::vector<uint8_t>& body) {
  if (body.size() > controller::kMaxBody) throw DeviceError("request body too long for one frame");
  Message m;
  m.type = static_cast<uint8_t>(type);
  m.length = body.size();
  for (size_t i = 0; i < body.size(); ++i) m.body[i] = body[i];
  using Clock = std::chrono::steady_clock;
  for (int attempt = 0; attempt < options_.attempts; ++attempt) {
    m.seq = ++seq_;
    uint8_t frame[controller::kMaxFrame];
    // A leading delimiter ends any partial frame the controller holds.
    const uint8_t delimiter = 0;
    transport_.Write(&delimiter, 1);
    transport_.Write(frame, controller::EncodeFrame(m, frame));
    const auto deadline = Clock::now() + std::chrono::milliseconds(options_.timeout_ms);
    for (;;) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
      if (left <= 0) break;
      const int byte = transport_.Read(static_cast<int>(left));
      if (byte < 0) break;
      Message r;
      controller::Reply error;
      if (decoder_.Feed(static_cast<uint8_t>(byte), &r, &error) !=
          controller::FrameDecoder::Result::kMessage)
        continue;
      const bool ours =
          (r.type == (0x80 | m.type) || r.type == controller::kErrorReply) && r.seq == m.seq;
      if (!ours || r.length < 1) continue;
      Reply reply;
      reply.code = static_cast<controller::Reply>(r.body[0]);
      reply.body.assign(r.body + 1, r.body + r.length);
      return reply;
    }
  }
  throw DeviceError(transport_.name() + ": no reply to command 0x" + ToHex(&m.type, 1) + " after " +
                    std::to_string(options_.attempts) + " attempts of " +
                    std::to_string(options_.timeout_ms) +
                    " ms (is the controller connected and powered?)");
}

namespace {

void ExpectOk(const Reply& r, const char* what) {
  if (r.code != controller::Reply::kOk) {
    throw DeviceError(std::string(what) + ": the controller replied " +
                      std::to_string(static_cast<int>(r.code)) + " (" +
                      controller::ToString(r.code) + ")");
  }
}

}  // namespace

std::string DescribeRefusal(const Reply& reply) {
  std::string text = "reply " + std::to_string(static_cast<int>(reply.code)) + " (" +
                     controller::ToString(reply.code) + ")";
  if (reply.code == controller::Reply::kParamsRejected && reply.body.size() >= 3) {
    const auto status = static_cast<params::BlobStatus>(reply.body[0]);
    text += std::string(": ") + params::ToString(status);
    if (reply.body[1] < params::FieldCount())
      text += std::string(", field ") + params::Fields()[reply.body[1]].name;
    if (reply.body[2] != params::kNoIndex) {
      text += std::string(", rule \"") +
              params::ToString(static_cast<params::Rule>(reply.body[2])) + "\"";
    }
  }
  return text;
}

DeviceInfo LinkClient::Ping() {
  const Reply r = Request(MessageType::kPing);
  ExpectOk(r, "ping");
  DeviceInfo info;
  if (r.body.size() >= 3) {
    info.protocol_version = r.body[0];
    info.max_targets = r.body[1];
    info.max_body = r.body[2];
  }
  if (info.protocol_version != controller::kProtocolVersion) {
    throw DeviceError(transport_.name() + ": the controller speaks link protocol " +
                      std::to_string(info.protocol_version) + ", this stemcut speaks " +
                      std::to_string(controller::kProtocolVersion) +
                      " (update the firmware or stemcut)");
  }
  return info;
}

Reply LinkClient::LoadTargets(const std::vector<controller::Target>& targets) {
  if (targets.size() > 255) throw DeviceError("more targets than the link can count (255)");
  const auto total = static_cast<uint8_t>(targets.size());
  size_t index = 0;
  do {
    const size_t n = std::min(controller::kMaxTargetsPerFrame, targets.size() - index);
    std::vector<uint8_t> body = {total, static_cast<uint8_t>(index), static_cast<uint8_t>(n)};
    for (size_t i = index; i < index + n; ++i) {
      for (float v :
           {targets[i].x_mm, targets[i].y_mm, targets[i].z_bottom_mm, targets[i].z_top_mm}) {
        uint32_t bits;
        std::memcpy(&bits, &v, 4);
        body.resize(body.size() + 4);
        params::PutU32(body.data() + body.size() - 4, bits);
      }
    }
    const Reply r = Request(MessageType::kLoadTargets, body);
    if (r.code != controller::Reply::kOk) return r;
    index += n;
  } while (index < targets.size());
  return Reply{};
}

controller::Reply LinkClient::Command(MessageType command) {
  if (command != MessageType::kHome && command != MessageType::kStart &&
      command != MessageType::kStop && command != MessageType::kReset) {
    throw DeviceError("not a cycle command");
  }
  return Request(command).code;
}

std::vector<uint8_t> LinkClient::ReadParamsBlob() {
  const Reply r = Request(MessageType::kReadParams);
  ExpectOk(r, "read params");
  return r.body;
}

Reply LinkClient::WriteParamsBlob(const std::vector<uint8_t>& blob) {
  return Request(MessageType::kWriteParams, blob);
}

DeviceStatus LinkClient::Status() {
  const Reply r = Request(MessageType::kStatus);
  ExpectOk(r, "status");
  if (r.body.size() < 14)
    throw DeviceError("status: reply too short (" + std::to_string(r.body.size()) + " bytes)");
  DeviceStatus s;
  s.state = static_cast<controller::State>(r.body[0]);
  s.alarm = static_cast<controller::Alarm>(r.body[1]);
  s.target = r.body[2];
  s.targets = r.body[3];
  s.harvested = r.body[4];
  s.last_on_time_ms = params::GetU32(r.body.data() + 5);
  s.params_fault = r.body[9] != 0;
  s.uptime_ms = params::GetU32(r.body.data() + 10);
  return s;
}

}  // namespace stemcut::device
