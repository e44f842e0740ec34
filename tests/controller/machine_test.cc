// The Machine (the firmware's main loop) over the plant's HAL: boot, the
// serial link end to end, parameters surviving a reboot, travel limits.
#include "stemcut/controller/machine.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <vector>

#include "plant_bench.h"
#include "stemcut/plant/safety_monitor.h"
#include "wire.h"

namespace stemcut::controller {
namespace {

struct Rig : PlantBench {
  Machine machine{hal};
  Rig() {
    PowerUp({{{100.0f, 150.0f, 150.0f, 190.0f}, 1.0f}});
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
        if (decoder.Feed(static_cast<uint8_t>(b), &reply, &error) == FrameDecoder::Result::kMessage)
          return reply;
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
  ASSERT_EQ(status.length, 15u);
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
  ASSERT_EQ(rig.Send(MessageType::kWriteParams, Blob(set), 1).body[0],
            static_cast<uint8_t>(Reply::kOk));
  std::vector<uint8_t> bad = Blob(params::Defaults());
  bad[12] ^= 0x40;  // a payload bit; the blob's own CRC catches it
  EXPECT_EQ(rig.Send(MessageType::kWriteParams, bad, 2).body[0],
            static_cast<uint8_t>(Reply::kParamsRejected));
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

// A load-targets body (total, index, n, then n targets).
std::vector<uint8_t> TargetsBody(uint8_t total, uint8_t index, const std::vector<Target>& targets) {
  std::vector<uint8_t> body = {total, index, static_cast<uint8_t>(targets.size())};
  for (const Target& t : targets) {
    for (float v : {t.x_mm, t.y_mm, t.z_bottom_mm, t.z_top_mm}) wire::PutF32(&body, v);
  }
  return body;
}

TEST(Machine, TargetsOutsideTheTravelAreRefused) {
  Rig rig;
  auto one = [](float x, float z_bottom) {
    return std::vector<Target>{{x, 150.0f, z_bottom, z_bottom + 40.0f}};
  };
  EXPECT_EQ(rig.Send(MessageType::kLoadTargets, TargetsBody(1, 0, one(100.0f, 150.0f)), 1).body[0],
            static_cast<uint8_t>(Reply::kOk));
  EXPECT_EQ(rig.Send(MessageType::kLoadTargets, TargetsBody(1, 0, one(500.0f, 150.0f)), 2).body[0],
            static_cast<uint8_t>(Reply::kTargetOutOfTravel));  // x beyond 480 mm
  EXPECT_EQ(
      rig.Send(MessageType::kLoadTargets, TargetsBody(1, 0, one(100.0f, 10.0f)), 3).body[0],
      static_cast<uint8_t>(Reply::kTargetOutOfTravel));  // 30 mm below z = 10 is under the floor
  EXPECT_EQ(rig.machine.controller().status().targets, 1u);  // the good list stays
}

// kMaxTargets targets in chunks of kMaxTargetsPerFrame: every chunk taken,
// the list in use only once complete; one more is refused, as are chunks
// out of order.
TEST(Machine, AFullTargetListLoadsInChunksAndOneMoreIsRefused) {
  Rig rig;
  std::vector<Target> all;
  for (uint32_t i = 0; i < config::kMaxTargets; ++i) {
    all.push_back({10.0f + 14.0f * static_cast<float>(i), 150.0f, 150.0f, 190.0f});
  }
  const uint8_t total = static_cast<uint8_t>(all.size());
  uint8_t seq = 1;
  for (size_t index = 0; index < all.size(); index += kMaxTargetsPerFrame) {
    const size_t n = std::min(kMaxTargetsPerFrame, all.size() - index);
    const std::vector<Target> chunk(all.begin() + static_cast<long>(index),
                                    all.begin() + static_cast<long>(index + n));
    const Message r = rig.Send(MessageType::kLoadTargets,
                               TargetsBody(total, static_cast<uint8_t>(index), chunk), seq++);
    ASSERT_EQ(r.body[0], static_cast<uint8_t>(Reply::kOk))
        << ToString(static_cast<Reply>(r.body[0]));
    ASSERT_EQ(r.length, 3u);
    EXPECT_EQ(r.body[2], index + n);
    EXPECT_EQ(rig.machine.controller().status().targets, index + n == all.size() ? all.size() : 0u);
  }
  EXPECT_EQ(rig.machine.controller().status().targets, config::kMaxTargets);
  // One more than it holds.
  EXPECT_EQ(rig.Send(MessageType::kLoadTargets, TargetsBody(total + 1, 0, {all[0]}), seq++).body[0],
            static_cast<uint8_t>(Reply::kTooManyTargets));
  EXPECT_EQ(rig.machine.controller().status().targets, config::kMaxTargets);  // unchanged
  // A chunk that does not continue the list being loaded.
  EXPECT_EQ(rig.Send(MessageType::kLoadTargets, TargetsBody(3, 0, {all[0]}), seq++).body[0], 0);
  EXPECT_EQ(rig.Send(MessageType::kLoadTargets, TargetsBody(3, 2, {all[2]}), seq++).body[0],
            static_cast<uint8_t>(Reply::kTargetsOutOfOrder));
  EXPECT_EQ(rig.Send(MessageType::kLoadTargets, TargetsBody(3, 1, {all[1], all[2]}), seq++).body[0],
            0);
  EXPECT_EQ(rig.machine.controller().status().targets, 3u);
  // Start with an incomplete list is refused.
  EXPECT_EQ(rig.Send(MessageType::kLoadTargets, TargetsBody(2, 0, {all[0]}), seq++).body[0], 0);
  EXPECT_EQ(rig.machine.controller().status().targets, 0u);
}

// A refused write leaves the flash bytes and the set in use as they were:
// the loaded target would leave the travel with the new approach offset.
TEST(Machine, ARefusedWriteLeavesTheFlashByteIdentical) {
  Rig rig;
  params::ParamSet first = params::Defaults();
  first.spot_diameter_mm = 0.8f;
  ASSERT_EQ(rig.Send(MessageType::kWriteParams, Blob(first), 1).body[0], 0);
  ASSERT_EQ(
      rig.Send(MessageType::kLoadTargets, TargetsBody(1, 0, {{100.0f, 150.0f, 40.0f, 80.0f}}), 2)
          .body[0],
      0);
  const std::vector<uint8_t> flash_before(rig.storage, rig.storage + sizeof rig.storage);
  params::ParamSet deeper = first;
  deeper.approach_below_mm = 60.0f;  // 40 - 60 < 0: below the floor for the loaded target
  deeper.spot_diameter_mm = 1.1f;
  const Message r = rig.Send(MessageType::kWriteParams, Blob(deeper), 3);
  EXPECT_EQ(r.body[0], static_cast<uint8_t>(Reply::kTargetOutOfTravel));
  const std::vector<uint8_t> flash_after(rig.storage, rig.storage + sizeof rig.storage);
  EXPECT_EQ(flash_after, flash_before);
  EXPECT_EQ(rig.machine.controller().params().spot_diameter_mm, 0.8f);
  Machine rebooted(rig.hal);
  rebooted.Boot();
  EXPECT_EQ(rebooted.controller().params().spot_diameter_mm, 0.8f);
}

// The machine, the plant and the safety monitor, with the link driven
// through the independent wire encoder and decoder: what the plant's pins
// show, tick by tick, against what the link acknowledged.
struct Cell : PlantBench {
  Machine machine{hal};
  plant::SafetyMonitor monitor{params::Defaults()};
  wire::Receiver receiver;
  uint8_t seq = 0;
  struct Seen {
    wire::Reply reply;
    uint32_t first_byte_ms;  // the tick its first byte left the controller
  };
  std::vector<Seen> replies;
  uint32_t partial_since = 0;
  bool partial = false;

  explicit Cell(size_t uart_bytes_per_tick = 0) {
    PowerUp({{{100.0f, 150.0f, 150.0f, 190.0f}, 3.0f}, {{200.0f, 160.0f, 150.0f, 190.0f}, 3.0f}});
    hal.set_uart_bytes_per_tick(uart_bytes_per_tick);
    machine.Boot();
    monitor.PowerUp(hal.NowMs());
  }
  void Write(const std::vector<uint8_t>& bytes) {
    for (uint8_t b : bytes) hal.to_controller().Push(b);
  }
  uint8_t Request(MessageType type, const std::vector<uint8_t>& body = {}) {
    Write(wire::Frame(static_cast<uint8_t>(type), ++seq, body));
    return seq;
  }
  // One tick; tells the monitor what the link acknowledged, then checks.
  void Tick() {
    machine.Step();
    const uint32_t now = hal.NowMs();
    for (int b = hal.from_controller().Pop(); b >= 0; b = hal.from_controller().Pop()) {
      if (!partial) {
        partial = true;
        partial_since = now;
      }
      if (auto r = receiver.Feed(static_cast<uint8_t>(b))) {
        replies.push_back({*r, partial_since});
        Acknowledged(*r);
      }
      if (b == 0) partial = false;
    }
    const char* broken = monitor.Check(plant, now);
    ASSERT_EQ(broken, nullptr) << "at " << now << " ms";
    hal.AdvanceTick();
  }
  void Acknowledged(const wire::Reply& r) {
    if (r.body.empty() || r.body[0] != 0) return;
    const auto type = static_cast<MessageType>(r.type & 0x7F);
    if (type == MessageType::kHome) monitor.HomeTaken(hal.NowMs());
    if (type == MessageType::kStart) monitor.StartTaken(hal.NowMs());
    if (type == MessageType::kStop || type == MessageType::kReset) monitor.StopTaken(hal.NowMs());
  }
  const Seen* ReplyTo(uint8_t s) const {
    for (const Seen& r : replies) {
      if (r.reply.seq == s) return &r;
    }
    return nullptr;
  }
  void RunUntil(uint32_t max_ms, const std::function<bool()>& done) {
    for (uint32_t i = 0; i < max_ms && !done(); ++i) {
      Tick();
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
  uint8_t State() {
    const uint8_t s = Request(MessageType::kStatus);
    RunUntil(100, [&] { return ReplyTo(s) != nullptr; });
    return ReplyTo(s) ? ReplyTo(s)->reply.body[1] : 0xFF;
  }
  // Homes, loads the two fruit, starts, and runs until the laser is on.
  void RunToCut() {
    const std::vector<Target> targets = {{100.0f, 150.0f, 150.0f, 190.0f},
                                         {200.0f, 160.0f, 150.0f, 190.0f}};
    Request(MessageType::kLoadTargets, TargetsBody(2, 0, targets));
    const uint8_t home = Request(MessageType::kHome);
    RunUntil(100, [&] { return ReplyTo(home) != nullptr; });
    ASSERT_NE(ReplyTo(home), nullptr);
    monitor.TargetsLoaded(targets.data(), 2);
    RunUntil(3000, [&] { return machine.controller().status().state == State::kIdle; });
    const uint8_t start = Request(MessageType::kStart);
    RunUntil(10000, [&] { return plant.laser(); });
    ASSERT_NE(ReplyTo(start), nullptr);
    ASSERT_EQ(ReplyTo(start)->reply.body[0], 0);
    ASSERT_TRUE(plant.laser()) << "never reached the cut";
    for (int i = 0; i < 200; ++i) Tick();  // well into the cut
    ASSERT_TRUE(plant.laser());
  }
};

// Stop and then start (or home) in one write, during a cut: the stop is
// taken, the laser pin is low in the tick its acknowledgment leaves, the
// start (or home) after it is refused for that tick, and the machine ends
// in alarm 8 (stopped), laser off, until a later start.
void StopBurstDuringACut(MessageType second, size_t uart_bytes_per_tick) {
  Cell cell(uart_bytes_per_tick);
  cell.RunToCut();
  if (::testing::Test::HasFatalFailure()) return;
  std::vector<uint8_t> burst = wire::Frame(static_cast<uint8_t>(MessageType::kStop), 101);
  const std::vector<uint8_t> then = wire::Frame(static_cast<uint8_t>(second), 102);
  burst.insert(burst.end(), then.begin(), then.end());
  cell.Write(burst);
  cell.RunUntil(200, [&] { return cell.ReplyTo(101) && cell.ReplyTo(102); });
  const Cell::Seen* stop = cell.ReplyTo(101);
  const Cell::Seen* other = cell.ReplyTo(102);
  ASSERT_NE(stop, nullptr);
  ASSERT_NE(other, nullptr);
  EXPECT_EQ(stop->reply.body[0], static_cast<uint8_t>(Reply::kOk));
  EXPECT_EQ(other->reply.body[0], static_cast<uint8_t>(Reply::kStopTakesPrecedence));
  EXPECT_FALSE(cell.plant.laser());
  for (int i = 0; i < 2000; ++i) {  // and it stays off
    cell.Tick();
    ASSERT_FALSE(cell.plant.laser()) << i;
  }
  const uint8_t status = cell.Request(MessageType::kStatus);
  cell.RunUntil(100, [&] { return cell.ReplyTo(status) != nullptr; });
  ASSERT_NE(cell.ReplyTo(status), nullptr);
  EXPECT_EQ(cell.ReplyTo(status)->reply.body[1], static_cast<uint8_t>(State::kAlarm));
  EXPECT_EQ(cell.ReplyTo(status)->reply.body[2], static_cast<uint8_t>(Alarm::kStopped));
  uint32_t last_on = 0;
  for (int i = 0; i < 4; ++i)
    last_on |= static_cast<uint32_t>(cell.ReplyTo(status)->reply.body[6 + i]) << (8 * i);
  EXPECT_GT(last_on, 200u);  // the stopped cut's on-time is reported
}

TEST(MachineStop, StopThenStartInOneWriteDuringACut) {
  StopBurstDuringACut(MessageType::kStart, 0);
}
TEST(MachineStop, StopThenHomeInOneWriteDuringACut) {
  StopBurstDuringACut(MessageType::kHome, 0);
}
TEST(MachineStop, StopThenStartAtTheLineRate) {
  StopBurstDuringACut(MessageType::kStart, 11);
}
TEST(MachineStop, StopThenResetInOneWriteDuringACut) {
  StopBurstDuringACut(MessageType::kReset, 11);
}

// The front panel: a stop queued with a start in the same tick wins, in
// either order, and the start is dropped (counted).
TEST(MachineStop, APanelStopTakesPrecedenceOverAPanelStartInTheSameTick) {
  for (const bool stop_first : {true, false}) {
    Cell cell;
    cell.RunToCut();
    if (::testing::Test::HasFatalFailure()) return;
    if (stop_first) {
      ASSERT_TRUE(cell.machine.Queue(Command::kStop));
      ASSERT_TRUE(cell.machine.Queue(Command::kStart));
    } else {
      ASSERT_TRUE(cell.machine.Queue(Command::kStart));
      ASSERT_TRUE(cell.machine.Queue(Command::kStop));
    }
    cell.monitor.StopTaken(cell.hal.NowMs());
    cell.Tick();
    EXPECT_FALSE(cell.plant.laser());
    EXPECT_EQ(cell.machine.panel_commands_dropped(), 1u);
    EXPECT_EQ(cell.State(), static_cast<uint8_t>(State::kAlarm));
  }
}

// Requests pipelined up to the window at the line rate (11 bytes per tick
// out): every one is answered, in order, and nothing is lost.
TEST(Machine, PipelinedRequestsAtTheLineRateAreAllAnsweredInOrder) {
  Cell cell(11);
  std::vector<uint8_t> sent;
  for (int round = 0; round < 50; ++round) {
    for (size_t k = 0; k < kLinkWindow; ++k) {
      sent.push_back(cell.Request(k % 2 ? MessageType::kReadParams : MessageType::kStatus));
    }
    cell.RunUntil(200, [&] { return cell.replies.size() == sent.size(); });
  }
  ASSERT_EQ(cell.replies.size(), sent.size());
  for (size_t i = 0; i < sent.size(); ++i) {
    EXPECT_EQ(cell.replies[i].reply.seq, sent[i]);
    EXPECT_EQ(cell.replies[i].reply.body[0], 0);
  }
  EXPECT_EQ(cell.machine.frames_rejected(), 0u);
}

// A beam glitch shorter than the debounce during a cut: the laser is off in
// the ticks the beam reads broken, then the cut goes on; the fruit still
// falls and is counted once.
TEST(Machine, ABeamGlitchDuringACutHoldsTheLaserOffAndTheCutGoesOn) {
  Cell cell;
  cell.RunToCut();
  if (::testing::Test::HasFatalFailure()) return;
  cell.plant.GlitchBeams(2);  // shorter than the default 5 ms debounce
  int off_ticks = 0;
  for (int i = 0; i < 10; ++i) {
    cell.Tick();
    off_ticks += cell.plant.laser() ? 0 : 1;
  }
  EXPECT_GE(off_ticks, 2);
  EXPECT_LE(off_ticks, 3);
  EXPECT_TRUE(cell.plant.laser());
  EXPECT_EQ(cell.machine.controller().status().state, State::kCut);
  cell.RunUntil(10000, [&] { return cell.machine.controller().status().harvested == 1; });
  EXPECT_EQ(cell.machine.controller().status().harvested, 1u);
}

}  // namespace
}  // namespace stemcut::controller
