// The host end of the controller's serial link (controller/link.h): one
// request, one reply, matched by sequence number, with a timeout and retries
// for lost frames. Replies to other sequence numbers and frames that fail
// their CRC are skipped.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "stemcut/controller/link.h"
#include "stemcut/device/serial_port.h"

namespace stemcut::device {

struct LinkOptions {
  int timeout_ms = 1000;  // per attempt, for the whole reply
  int attempts = 3;       // a request is sent at most this often

  bool Validate(std::string* error) const;
};

struct Reply {
  controller::Reply code = controller::Reply::kOk;
  std::vector<uint8_t> body;  // after the code byte
};

// The controller's answer to a ping.
struct DeviceInfo {
  uint32_t protocol_version = 0;
  uint32_t max_targets = 0;
  uint32_t max_body = 0;
};

// The controller's status reply, decoded.
struct DeviceStatus {
  controller::State state = controller::State::kAlarm;
  controller::Alarm alarm = controller::Alarm::kNone;
  uint32_t target = 0, targets = 0, harvested = 0;
  uint32_t last_on_time_ms = 0;
  bool params_fault = false;  // running on compiled-in defaults (no valid set in its flash)
  uint32_t uptime_ms = 0;     // since its power-up
};

// A refusal's code and, for a refused parameter blob, which check failed:
// "reply 6 (...): field expected_cut_time_s: the rule ... is broken".
std::string DescribeRefusal(const Reply& reply);

class LinkClient {
 public:
  LinkClient(Transport& transport, const LinkOptions& options);

  // Sends a command and waits for its reply; DeviceError when none comes.
  Reply Request(controller::MessageType type, const std::vector<uint8_t>& body = {});

  // Checks that the controller answers and speaks this protocol version
  // (DeviceError otherwise).
  DeviceInfo Ping();
  std::vector<uint8_t> ReadParamsBlob();
  // The controller's reply (kOk: stored in flash and in use; a refusal's
  // body says which check failed, see DescribeRefusal).
  Reply WriteParamsBlob(const std::vector<uint8_t>& blob);
  // The whole list, in chunks of kMaxTargetsPerFrame: kOk, or the first
  // refusal (the list is then not in use).
  Reply LoadTargets(const std::vector<controller::Target>& targets);
  // Home, start, stop or reset: kOk when taken, else why not.
  controller::Reply Command(controller::MessageType command);
  DeviceStatus Status();

 private:
  Transport& transport_;
  LinkOptions options_;
  uint8_t seq_ = 0;
  controller::FrameDecoder decoder_;
};

}  // namespace stemcut::device
