// The Machine (the firmware's main loop) over the plant's HAL: boot, the
// serial link end to end, parameters surviving a reboot, travel limits.
#include <gtest/gtest.h>

#include <vector>

#include "stemcut/controller/machine.h"
#include "stemcut/plant/plant.h"
#include "stemcut/plant/sim_hal.h"

namespace stemcut::controller {
namespace {

struct Rig {
  uint8_t storage[2048];
  plant::RamFlash flash{storage, sizeof storage, 1024};
  plant::Plant plant;
  plant::SimHal hal{plant, flash};
  Machine machine{hal};
  Rig() {
    plant::Fruit fruit{{100.0f, 150.0f, 150.0f, 190.0f}, 1.0f};
    plant.Reset(plant::Config{}, &fruit, 1, plant::FaultSpec{});
    machine.Boot();
  }
  // Sends one frame, runs ticks until a whole reply frame is back.
  Message Send(MessageType type, const std::vector<uint8_t>& body, uint8_t seq) {
    Message m;
    m.type = static_cast<uint8_t>(type);
    m.seq = seq;
    m.length = body.size();
    for (size_t i = 0; i < body.size(); ++i) m.body[i] = body[i];
    return SendRaw(Encode(m));
  }
  static std::vector<uint8_t> Encode(const Message& m) {
    std::vector<uint8_t> frame(kMaxFrame);
    frame.resize(EncodeFrame(m, frame.data()));
    return frame;
  }
  Message SendRaw(const std::vector<uint8_t>& frame) {
    for (uint8_t b : frame) hal.to_controller().Push(b);
    FrameDecoder decoder;
    Message reply;
    Reply error;
    for (int tick = 0; tick < 10; ++tick) {
      machine.Step();
      hal.AdvanceTick();
      for (int b = hal.from_controller().Pop(); b >= 0; b = hal.from_controller().Pop()) {
        if (decoder.Feed(static_cast<uint8_t>(b), &reply, &error) == FrameDecoder::Result::kMessage) return reply;
      }
    }
    ADD_FAILURE() << "no reply";
    return reply;
  }
};

std::vector<uint8_t> Blob(const params::ParamSet& set) {
  std::vector<uint8_t> blob(params::kMaxBlobSize);
  size_t n = 0;
  EXPECT_TRUE(params::Encode(set, blob.data(), blob.size(), &n).ok());
  blob.resize(n);
  return blob;
}

TEST(Machine, BootsOnDefaultsWithAFaultFromEmptyFlashWithTheLaserOff) {
  Rig rig;
  EXPECT_TRUE(rig.machine.boot_params().fault);
  EXPECT_TRUE(rig.machine.controller().status().params_fault);  // visible in the status reply
  const Message status = rig.Send(MessageType::kStatus, {}, 3);
  ASSERT_EQ(status.length, 11u);
  EXPECT_EQ(status.body[10], 1);
  rig.machine.Step();
  EXPECT_FALSE(rig.plant.laser());
  EXPECT_EQ(rig.machine.controller().status().state, State::kAlarm);
  EXPECT_EQ(rig.machine.controller().status().alarm, Alarm::kNotHomed);
}

TEST(Machine, ParametersWrittenOverTheLinkAreInUseAndSurviveAReboot) {
  Rig rig;
  params::ParamSet set = params::Defaults();
  set.spot_diameter_mm = 0.77f;
  set.provenance[0] = 0xAB;
  const Message reply = rig.Send(MessageType::kWriteParams, Blob(set), 42);
  EXPECT_EQ(reply.type, 0x80 | static_cast<uint8_t>(MessageType::kWriteParams));
  EXPECT_EQ(reply.seq, 42);
  EXPECT_EQ(reply.body[0], static_cast<uint8_t>(Reply::kOk));
  EXPECT_EQ(rig.machine.controller().params().spot_diameter_mm, 0.77f);
  EXPECT_FALSE(rig.machine.controller().status().params_fault);

  // A reboot: a new machine on the same flash loads the stored set.
  Machine rebooted(rig.hal);
  rebooted.Boot();
  EXPECT_FALSE(rebooted.boot_params().fault);
  EXPECT_EQ(rebooted.boot_params().sequence, 1u);
  EXPECT_EQ(rebooted.controller().params().spot_diameter_mm, 0.77f);
  EXPECT_EQ(rebooted.controller().params().provenance[0], 0xAB);
}

TEST(Machine, ACorruptedBlobIsRefusedAndTheSetInUseKept) {
  Rig rig;
  params::ParamSet set = params::Defaults();
  set.spot_diameter_mm = 0.77f;
  ASSERT_EQ(rig.Send(MessageType::kWriteParams, Blob(set), 1).body[0], static_cast<uint8_t>(Reply::kOk));
  std::vector<uint8_t> bad = Blob(params::Defaults());
  bad[12] ^= 0x40;  // a payload bit; the blob's own CRC catches it
  EXPECT_EQ(rig.Send(MessageType::kWriteParams, bad, 2).body[0], static_cast<uint8_t>(Reply::kParamsRejected));
  EXPECT_EQ(rig.machine.controller().params().spot_diameter_mm, 0.77f);
  Machine rebooted(rig.hal);
  rebooted.Boot();
  EXPECT_EQ(rebooted.controller().params().spot_diameter_mm, 0.77f);
}

TEST(Machine, AFrameFailingItsCrcGetsAFrameErrorReply) {
  Rig rig;
  Message m;
  m.type = static_cast<uint8_t>(MessageType::kPing);
  m.seq = 9;
  std::vector<uint8_t> frame = Rig::Encode(m);
  frame[2] ^= 0x01;
  const Message reply = rig.SendRaw(frame);
  EXPECT_EQ(reply.type, kFrameErrorReply);
  EXPECT_EQ(reply.body[0], static_cast<uint8_t>(Reply::kBadCrc));
  EXPECT_EQ(rig.machine.frames_rejected(), 1u);
}

TEST(Machine, TargetsOutsideTheTravelAreRefused) {
  Rig rig;
  auto targets = [](float x, float z_bottom) {
    std::vector<uint8_t> body = {1};
    const float t[4] = {x, 150.0f, z_bottom, z_bottom + 40.0f};
    const auto* p = reinterpret_cast<const uint8_t*>(t);
    body.insert(body.end(), p, p + 16);
    return body;
  };
  EXPECT_EQ(rig.Send(MessageType::kLoadTargets, targets(100.0f, 150.0f), 1).body[0], static_cast<uint8_t>(Reply::kOk));
  EXPECT_EQ(rig.Send(MessageType::kLoadTargets, targets(500.0f, 150.0f), 2).body[0],
            static_cast<uint8_t>(Reply::kTargetOutOfTravel));  // x beyond 480 mm
  EXPECT_EQ(rig.Send(MessageType::kLoadTargets, targets(100.0f, 10.0f), 3).body[0],
            static_cast<uint8_t>(Reply::kTargetOutOfTravel));  // 30 mm below z = 10 is under the floor
  EXPECT_EQ(rig.machine.controller().status().targets, 1u);  // the good list stays
}

}  // namespace
}  // namespace stemcut::controller
