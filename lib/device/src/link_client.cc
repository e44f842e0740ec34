#include "stemcut/device/link_client.h"

#include <chrono>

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

LinkClient::LinkClient(Transport& transport, const LinkOptions& options) : transport_(transport), options_(options) {}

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
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
      if (left <= 0) break;
      const int byte = transport_.Read(static_cast<int>(left));
      if (byte < 0) break;
      Message r;
      controller::Reply error;
      if (decoder_.Feed(static_cast<uint8_t>(byte), &r, &error) != controller::FrameDecoder::Result::kMessage) continue;
      if (r.type != (0x80 | m.type) || r.seq != m.seq || r.length < 1) continue;  // not ours
      Reply reply;
      reply.code = static_cast<controller::Reply>(r.body[0]);
      reply.body.assign(r.body + 1, r.body + r.length);
      return reply;
    }
  }
  throw DeviceError(transport_.name() + ": no reply to command 0x" + ToHex(&m.type, 1) + " after " + std::to_string(options_.attempts) + " attempts of " +
                    std::to_string(options_.timeout_ms) + " ms (is the controller connected and powered?)");
}

namespace {

void ExpectOk(const Reply& r, const char* what) {
  if (r.code != controller::Reply::kOk) {
    throw DeviceError(std::string(what) + ": the controller replied " + std::to_string(static_cast<int>(r.code)) +
                      " (" + controller::ToString(r.code) + ")");
  }
}

}  // namespace

void LinkClient::Ping() { ExpectOk(Request(MessageType::kPing), "ping"); }

std::vector<uint8_t> LinkClient::ReadParamsBlob() {
  const Reply r = Request(MessageType::kReadParams);
  ExpectOk(r, "read params");
  return r.body;
}

controller::Reply LinkClient::WriteParamsBlob(const std::vector<uint8_t>& blob) {
  return Request(MessageType::kWriteParams, blob).code;
}

DeviceStatus LinkClient::Status() {
  const Reply r = Request(MessageType::kStatus);
  ExpectOk(r, "status");
  if (r.body.size() < 10) throw DeviceError("status: reply too short (" + std::to_string(r.body.size()) + " bytes)");
  DeviceStatus s;
  s.state = static_cast<controller::State>(r.body[0]);
  s.alarm = static_cast<controller::Alarm>(r.body[1]);
  s.target = r.body[2];
  s.targets = r.body[3];
  s.harvested = r.body[4];
  s.last_on_time_ms = params::GetU32(r.body.data() + 5);
  s.params_fault = r.body[9] != 0;
  return s;
}

}  // namespace stemcut::device
