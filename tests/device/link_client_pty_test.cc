// lib/device's client and serial port against a pseudo-terminal, with the
// controller's own machine (over the plant model) at the far end: the bytes
// cross a real tty in raw mode, as they do to the board. What is checked is
// what the plant sees (its flash bytes, its status as the link reports it),
// and how the client copes with lost replies and a silent controller.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <stdlib.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <mutex>
#include <thread>
#include <vector>

#include "stemcut/controller/link.h"
#include "stemcut/controller/machine.h"
#include "stemcut/device/link_client.h"
#include "stemcut/device/serial_port.h"
#include "stemcut/paramio/param_files.h"
#include "stemcut/params/schema.h"
#include "stemcut/plant/plant.h"
#include "stemcut/plant/sim_hal.h"

namespace stemcut::device {
namespace {

using controller::MessageType;
using controller::Reply;

// The controller at the pty's master end, stepped one control tick per
// millisecond of its simulated clock, as fast as the host allows.
class PtyController {
 public:
  PtyController() : flash_(storage_, sizeof storage_, 1024), hal_(plant_, flash_), machine_(hal_) {
    master_ = posix_openpt(O_RDWR | O_NOCTTY);
    if (master_ < 0 || grantpt(master_) != 0 || unlockpt(master_) != 0) return;
    slave_ = ptsname(master_);
    plant_.Reset(plant::Config{}, fruit_, 1, plant::FaultSpec{});
    machine_.Boot();
    thread_ = std::thread([this] { Serve(); });
  }
  ~PtyController() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (master_ >= 0) close(master_);
  }
  const std::string& slave() const { return slave_; }

  // The flash as the part holds it, between two ticks.
  std::vector<uint8_t> FlashBytes() {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::vector<uint8_t>(storage_, storage_ + sizeof storage_);
  }
  // The next `n` bytes from the host are lost on the line.
  void DropNextBytes(int n) { drop_ = n; }
  // The controller stops answering (it still reads).
  void GoSilent() { silent_ = true; }

 private:
  void Serve() {
    uint8_t buffer[256];
    while (!stop_) {
      pollfd p{master_, POLLIN, 0};
      if (poll(&p, 1, 1) > 0 && (p.revents & POLLIN)) {
        const ssize_t n = read(master_, buffer, sizeof buffer);
        std::lock_guard<std::mutex> lock(mutex_);
        for (ssize_t i = 0; i < n; ++i) {
          if (drop_ > 0) {
            --drop_;
            continue;
          }
          hal_.to_controller().Push(buffer[i]);
        }
      }
      std::lock_guard<std::mutex> lock(mutex_);
      machine_.Step();
      hal_.AdvanceTick();
      std::vector<uint8_t> out;
      for (int b = hal_.from_controller().Pop(); b >= 0; b = hal_.from_controller().Pop())
        out.push_back(static_cast<uint8_t>(b));
      if (!silent_ && !out.empty()) {
        EXPECT_EQ(write(master_, out.data(), out.size()), static_cast<ssize_t>(out.size()));
      }
    }
  }

  uint8_t storage_[4096];
  plant::RamFlash flash_;
  plant::Plant plant_;
  plant::Fruit fruit_[1] = {{{100.0f, 150.0f, 150.0f, 190.0f}, 2.0f}};
  plant::SimHal hal_;
  controller::Machine machine_;
  int master_ = -1;
  std::string slave_;
  std::mutex mutex_;
  std::atomic<bool> stop_{false}, silent_{false};
  std::atomic<int> drop_{0};
  std::thread thread_;
};

LinkOptions Options(int timeout_ms, int attempts) {
  LinkOptions options;
  options.timeout_ms = timeout_ms;
  options.attempts = attempts;
  return options;
}

bool Contains(const std::vector<uint8_t>& haystack, const std::vector<uint8_t>& needle) {
  return std::search(haystack.begin(), haystack.end(), needle.begin(), needle.end()) !=
         haystack.end();
}

TEST(LinkClientOverPty, PingParamsTargetsAndStatusReachTheController) {
  PtyController controller;
  ASSERT_FALSE(controller.slave().empty()) << "no pseudo-terminal";
  SerialPort port(controller.slave(), 115200);
  LinkClient client(port, LinkOptions{});

  const DeviceInfo info = client.Ping();
  EXPECT_EQ(info.protocol_version, controller::kProtocolVersion);
  EXPECT_EQ(info.max_targets, controller::config::kMaxTargets);
  EXPECT_EQ(info.max_body, controller::kMaxBody);

  // A set with one field changed is stored in the part's flash and read back.
  params::ParamSet set = params::Defaults();
  set.expected_cut_time_s = 2.5f;
  const std::vector<uint8_t> blob = paramio::ParamsToBlob(set);
  ASSERT_FALSE(Contains(controller.FlashBytes(), blob));
  const Reply stored = client.WriteParamsBlob(blob).code;
  EXPECT_EQ(stored, Reply::kOk);
  EXPECT_TRUE(Contains(controller.FlashBytes(), blob)) << "the acknowledged set is not in flash";
  EXPECT_EQ(client.ReadParamsBlob(), blob);

  // A blob with a broken CRC is refused, says why, and leaves the flash as it was.
  std::vector<uint8_t> broken = blob;
  broken.back() ^= 0x01;
  const std::vector<uint8_t> flash_before = controller.FlashBytes();
  const device::Reply refused = client.WriteParamsBlob(broken);
  EXPECT_EQ(refused.code, Reply::kParamsRejected);
  EXPECT_NE(DescribeRefusal(refused).find(params::ToString(params::BlobStatus::kBadCrc)),
            std::string::npos)
      << DescribeRefusal(refused);
  EXPECT_EQ(controller.FlashBytes(), flash_before);

  // More targets than one frame holds arrive in chunks, all of them.
  std::vector<controller::Target> targets;
  for (size_t i = 0; i < controller::kMaxTargetsPerFrame + 2; ++i)
    targets.push_back({100.0f + 10.0f * i, 150.0f, 150.0f, 190.0f});
  EXPECT_EQ(client.LoadTargets(targets).code, Reply::kOk);
  const DeviceStatus status = client.Status();
  EXPECT_EQ(status.targets, targets.size());
  EXPECT_EQ(status.harvested, 0u);
  EXPECT_FALSE(status.params_fault);
  EXPECT_EQ(client.Command(MessageType::kHome), Reply::kOk);
}

TEST(LinkClientOverPty, ALostRequestIsSentAgain) {
  PtyController controller;
  ASSERT_FALSE(controller.slave().empty()) << "no pseudo-terminal";
  SerialPort port(controller.slave(), 115200);
  LinkClient client(port, Options(200, 3));
  controller.DropNextBytes(3);  // the first request arrives broken
  EXPECT_EQ(client.Ping().protocol_version, controller::kProtocolVersion);
}

TEST(LinkClientOverPty, ASilentControllerIsADeviceErrorAfterEveryAttempt) {
  PtyController controller;
  ASSERT_FALSE(controller.slave().empty()) << "no pseudo-terminal";
  SerialPort port(controller.slave(), 115200);
  LinkClient client(port, Options(100, 2));
  controller.GoSilent();
  const auto start = std::chrono::steady_clock::now();
  EXPECT_THROW(client.Status(), DeviceError);
  const double waited_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  EXPECT_GE(waited_ms, 2 * 100 * 0.9);  // both attempts waited out
}

}  // namespace
}  // namespace stemcut::device
