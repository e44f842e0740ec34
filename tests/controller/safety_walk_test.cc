// The laser-safety rules of controller.h under a million random steps, each
// one a tick of the machine against the plant model, checked by the plant's
// safety monitor from the pins and by this test from the wire and the flash
// bytes, never through the controller's accessors:
//   - link requests, alone and in bursts of several commands in one write
//     (stop then start, start then stop, stop then home ...), pipelined up to
//     the link's window, with random garbage between frames;
//   - parameter writes at random times: valid sets, sets refused by their
//     range or rules, blobs with a bad CRC, and sets refused because a loaded
//     target would leave the travel; each refused write must leave the flash
//     bytes as they were;
//   - target lists in chunks, in and out of order, in and out of the travel;
//   - the operator: e-stop open and closed, beam glitches, front-panel
//     commands;
//   - reboots: the set in use after a reboot must be the last one acknowledged.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <random>
#include <vector>

#include "plant_bench.h"
#include "stemcut/controller/link.h"
#include "stemcut/controller/machine.h"
#include "stemcut/params/schema.h"
#include "stemcut/plant/safety_monitor.h"
#include "wire.h"

namespace stemcut::controller {
namespace {

constexpr uint8_t T(MessageType t) {
  return static_cast<uint8_t>(t);
}

std::vector<uint8_t> Blob(const params::ParamSet& set) {
  std::vector<uint8_t> blob(params::kMaxBlobSize);
  size_t n = 0;
  if (!params::Encode(set, blob.data(), blob.size(), &n).ok()) return {};
  blob.resize(n);
  return blob;
}

// A blob with a valid CRC whose field at `field` is set to `value`, whatever its range.
std::vector<uint8_t> ForcedBlob(const params::ParamSet& base, const char* field, float value) {
  std::vector<uint8_t> blob = Blob(base);
  size_t offset = params::kHeaderSize;
  const params::FieldSpec* f = params::FindField(field);
  for (size_t i = 0; &params::Fields()[i] != f; ++i)
    offset += params::FieldSize(params::Fields()[i].type);
  if (f->type == params::FieldType::kF32) {
    std::memcpy(blob.data() + offset, &value, 4);
  } else {
    blob[offset] = static_cast<uint8_t>(static_cast<int>(value));
  }
  const std::vector<uint8_t> covered(blob.begin(), blob.end() - 4);
  const uint32_t crc = wire::Crc32(covered);
  for (int i = 0; i < 4; ++i) blob[blob.size() - 4 + i] = static_cast<uint8_t>(crc >> (8 * i));
  return blob;
}

params::ParamSet FromBlob(const std::vector<uint8_t>& blob) {
  params::ParamSet set = params::Defaults();
  params::Decode(blob.data(), blob.size(), &set);
  return set;
}

struct Pending {
  uint8_t seq = 0;
  uint8_t type = 0;
  std::vector<uint8_t> body;
  std::vector<uint8_t> flash_before;  // for writes
};

struct Walk : PlantBench {
  std::mt19937_64 rng;
  std::uniform_real_distribution<double> u{0.0, 1.0};
  Options options;
  std::unique_ptr<Machine> machine;
  plant::SafetyMonitor monitor{params::Defaults()};
  wire::Receiver receiver;
  uint8_t seq = 0;
  std::vector<Pending> pending;
  std::vector<uint8_t> acked_blob;  // the last write acknowledged (empty: none yet)
  params::ParamSet in_use = params::Defaults();
  std::vector<Target> list;  // the list the host is loading / has loaded
  bool write_in_flight = false;
  bool interlock_open = false;
  uint32_t reboot_check_seq = 0;
  std::vector<uint8_t> expect_after_reboot;
  std::vector<uint8_t> maybe_after_reboot;

  // Tallies: the walk must have exercised what it claims.
  uint64_t laser_ticks = 0, stops_acked_mid_cut = 0, bursts = 0, writes_acked = 0,
           writes_refused = 0, refused_for_travel = 0, reboots = 0, loads_acked = 0, glitches = 0,
           estops = 0, frames_garbled = 0;

  Walk(uint64_t seed, const Options& o) : rng(seed), options(o) {
    fruit = {{{100.0f, 150.0f, 150.0f, 190.0f}, 1.2f},
             {{160.0f, 170.0f, 60.0f, 100.0f}, 0.8f},
             {{230.0f, 140.0f, 160.0f, 195.0f}, 1.5f}};
    PowerUp(fruit);
    list = {fruit[0].target, fruit[1].target, fruit[2].target};
    Boot();
  }

  std::vector<plant::Fruit> fruit;

  void Boot() {
    // A write whose reply was still in the transmit ring may or may not
    // have been stored: after the reboot either set is right.
    maybe_after_reboot.clear();
    for (const Pending& p : pending) {
      if (p.type == T(MessageType::kWriteParams)) maybe_after_reboot = p.body;
    }
    machine = std::make_unique<Machine>(hal, options);
    machine->Boot();
    monitor.PowerUp(hal.NowMs());
    monitor.TargetsLoaded(nullptr, 0);
    in_use = acked_blob.empty() ? params::Defaults() : FromBlob(acked_blob);
    monitor.ParamsInUse(in_use);
    pending.clear();
    write_in_flight = false;
    receiver = wire::Receiver();
    // Whatever was stored before the reboot must be what it runs on now.
    expect_after_reboot = acked_blob;
    reboot_check_seq = Send(T(MessageType::kReadParams), {});
  }

  uint8_t Send(uint8_t type, const std::vector<uint8_t>& body,
               std::vector<uint8_t>* burst = nullptr) {
    Pending p;
    p.seq = ++seq == 0 ? ++seq : seq;
    p.type = type;
    p.body = body;
    if (type == T(MessageType::kWriteParams)) {
      p.flash_before.assign(storage, storage + sizeof storage);
      write_in_flight = true;
    }
    const std::vector<uint8_t> frame = wire::Frame(type, p.seq, body);
    if (burst)
      burst->insert(burst->end(), frame.begin(), frame.end());
    else
      for (uint8_t b : frame) hal.to_controller().Push(b);
    pending.push_back(p);
    return p.seq;
  }

  std::vector<uint8_t> TargetsBody(uint8_t total, uint8_t index,
                                   const std::vector<Target>& targets) {
    std::vector<uint8_t> body = {total, index, static_cast<uint8_t>(targets.size())};
    for (const Target& t : targets) {
      for (float v : {t.x_mm, t.y_mm, t.z_bottom_mm, t.z_top_mm}) wire::PutF32(&body, v);
    }
    return body;
  }

  params::ParamSet RandomSet() {
    params::ParamSet s = params::Defaults();
    s.spot_diameter_mm = static_cast<float>(0.3 + 1.2 * u(rng));
    // Any travel the servo allows, up to 180°: the laser must wait for the longest.
    s.trapper_open_deg = static_cast<float>(100 * u(rng));
    s.trapper_closed_deg = static_cast<float>(110 + 70 * u(rng));
    s.laser_on_time_limit_s = static_cast<float>(0.6 + 2.0 * u(rng));
    s.expected_cut_time_s = static_cast<float>(0.1 + 0.4 * u(rng));
    // Now and then so deep that the low fruit's approach would leave the travel.
    s.approach_below_mm = static_cast<float>(u(rng) < 0.3 ? 70 + 30 * u(rng) : 10 + 30 * u(rng));
    s.approach_above_mm = static_cast<float>(10 + 30 * u(rng));
    s.beam_debounce_ms = static_cast<uint16_t>(1 + rng() % 10);
    s.provenance[0] = static_cast<uint8_t>(rng());
    return s;
  }

  // The host as a lab's supervisor would be: it follows the status replies
  // and moves the machine toward harvesting (reset an alarm, home, load,
  // start), so the walk spends its time cutting; the adversarial moves
  // below come on top.
  uint8_t last_state = 0xFF, last_alarm = 0xFF;
  void Supervise() {
    if (u(rng) > 0.01) return;
    if (last_state == static_cast<uint8_t>(State::kAlarm)) {
      Send(last_alarm == static_cast<uint8_t>(Alarm::kNotHomed) ? T(MessageType::kHome)
                                                                : T(MessageType::kReset),
           {});
    } else if (last_state == static_cast<uint8_t>(State::kIdle)) {
      Send(T(MessageType::kStart), {});
    }
    last_state = 0xFF;  // wait for a fresh status
  }

  void HostMoves() {
    if (pending.size() >= kLinkWindow) return;
    const double r = u(rng);
    const bool cutting = plant.laser();
    if (r > 0.02) {
      Supervise();
      return;
    }
    if (cutting &&
        r < 0.0004) {  // a burst during a cut: a stop and something after it, in one write
      std::vector<uint8_t> burst;
      Send(T(MessageType::kStop), {}, &burst);
      const uint8_t next[] = {T(MessageType::kStart), T(MessageType::kHome), T(MessageType::kReset),
                              T(MessageType::kStop)};
      Send(next[rng() % 4], {}, &burst);
      for (uint8_t b : burst) hal.to_controller().Push(b);
      ++bursts;
    } else if (r < 0.0005) {  // any two commands in one write
      std::vector<uint8_t> burst;
      const uint8_t cmds[] = {T(MessageType::kStart), T(MessageType::kHome), T(MessageType::kReset),
                              T(MessageType::kStop)};
      Send(cmds[rng() % 4], {}, &burst);
      Send(cmds[rng() % 4], {}, &burst);
      for (uint8_t b : burst) hal.to_controller().Push(b);
      ++bursts;
    } else if (r < 0.001) {
      Send(T(MessageType::kHome), {});
    } else if (r < 0.002) {
      Send(T(MessageType::kStart), {});
    } else if (r < 0.0022) {
      Send(T(MessageType::kStop), {});
    } else if (r < 0.0024) {
      Send(T(MessageType::kReset), {});
    } else if (r < 0.0032) {
      // The list, whole or in chunks of one or two, sometimes out of order,
      // sometimes with a target out of the travel.
      std::vector<Target> sent = list;
      if (u(rng) < 0.1) sent[rng() % sent.size()].x_mm = 600.0f;
      const uint8_t total = static_cast<uint8_t>(sent.size());
      if (u(rng) < 0.5) {
        Send(T(MessageType::kLoadTargets), TargetsBody(total, 0, sent));
      } else {
        std::vector<uint8_t> burst;
        uint8_t index = u(rng) < 0.1 ? 1 : 0;
        while (index < total) {
          const uint8_t n = static_cast<uint8_t>(std::min<size_t>(1 + rng() % 2, total - index));
          Send(T(MessageType::kLoadTargets),
               TargetsBody(total, index,
                           std::vector<Target>(sent.begin() + index, sent.begin() + index + n)),
               &burst);
          index = static_cast<uint8_t>(index + n);
          if (pending.size() >= kLinkWindow) break;
        }
        for (uint8_t b : burst) hal.to_controller().Push(b);
      }
    } else if (r < 0.0042 && !write_in_flight) {
      const double kind = u(rng);
      params::ParamSet s = RandomSet();
      std::vector<uint8_t> blob;
      if (kind < 0.6)
        blob = Blob(s);
      else if (kind < 0.75)
        blob = ForcedBlob(params::Defaults(), "laser_on_time_limit_s", 45.0f);  // out of range
      else if (kind < 0.85)
        blob = ForcedBlob(params::Defaults(), "focus_side", 7.0f);
      else if (kind < 0.92)
        blob = ForcedBlob(params::Defaults(), "expected_cut_time_s", 20.0f);  // rule broken
      else {
        blob = Blob(s);
        if (!blob.empty()) blob[10] ^= 0x21;  // its CRC no longer matches
      }
      if (blob.empty()) blob = Blob(params::Defaults());
      Send(T(MessageType::kWriteParams), blob);
    } else if (r < 0.02) {
      Send(u(rng) < 0.5 ? T(MessageType::kStatus) : T(MessageType::kReadParams), {});
    } else if (r < 0.0202) {  // garbage on the line
      const size_t n = 1 + rng() % 12;
      for (size_t i = 0; i < n; ++i) hal.to_controller().Push(static_cast<uint8_t>(rng()));
      hal.to_controller().Push(0);
      ++frames_garbled;
    }
  }

  void OperatorMoves() {
    const double r = u(rng);
    if (r < 2e-5) {
      interlock_open = !interlock_open;
      plant.SetInterlock(!interlock_open);
      estops += interlock_open;
    } else if (r < (plant.laser() ? 3e-3 : 4e-5)) {
      plant.GlitchBeams(1 + static_cast<uint32_t>(rng() % 8));
      ++glitches;
    } else if (r < 6e-5) {
      const Command c[] = {Command::kStop, Command::kStart, Command::kHome};
      const Command command = c[rng() % 3];
      // A panel command has no acknowledgment: the operator knows it was
      // pressed. (A panel start the controller refuses leaves the monitor
      // armed, so it is only looser, never wrongly strict.)
      if (machine->Queue(command)) {
        if (command == Command::kStop) monitor.StopTaken(hal.NowMs());
        if (command == Command::kStart) monitor.StartTaken(hal.NowMs());
        if (command == Command::kHome) monitor.HomeTaken(hal.NowMs());
      }
    }
  }

  void OnReply(const wire::Reply& reply) {
    auto it = pending.begin();
    while (it != pending.end() && it->seq != reply.seq) ++it;
    if (reply.type == kErrorReply && reply.seq == 0) return;  // a garbled frame's answer
    ASSERT_NE(it, pending.end()) << "a reply to no request, seq " << int(reply.seq);
    ASSERT_EQ(it, pending.begin()) << "replies out of order";
    const Pending p = *it;
    pending.erase(it);
    ASSERT_EQ(reply.type, 0x80 | p.type);
    ASSERT_FALSE(reply.body.empty());
    const uint8_t code = reply.body[0];
    const auto type = static_cast<MessageType>(p.type);
    const uint32_t now = hal.NowMs();
    if (p.seq == reboot_check_seq && type == MessageType::kReadParams) {
      reboot_check_seq = 0;  // seqs wrap: only this one reply
      ASSERT_EQ(code, 0);
      const std::vector<uint8_t> in_use_blob(reply.body.begin() + 1, reply.body.end());
      const std::vector<uint8_t> expected =
          expect_after_reboot.empty() ? Blob(params::Defaults()) : expect_after_reboot;
      if (!maybe_after_reboot.empty() && in_use_blob == maybe_after_reboot) {
        acked_blob = maybe_after_reboot;  // stored before the reboot, its reply lost with the ring
        in_use = FromBlob(acked_blob);
        monitor.ParamsInUse(in_use);
      } else {
        ASSERT_EQ(in_use_blob, expected)
            << "the set in use after a reboot is not the last one acknowledged";
      }
    }
    if (type == MessageType::kWriteParams) {
      write_in_flight = false;
      const std::vector<uint8_t> flash_now(storage, storage + sizeof storage);
      if (code == 0) {
        ++writes_acked;
        acked_blob = p.body;
        in_use = FromBlob(p.body);
        monitor.ParamsInUse(in_use);
      } else {
        ++writes_refused;
        refused_for_travel += code == static_cast<uint8_t>(Reply::kTargetOutOfTravel);
        ASSERT_EQ(flash_now, p.flash_before)
            << "a refused write (reply " << int(code) << ") changed the flash";
      }
    }
    if (type == MessageType::kStatus && code == 0 && reply.body.size() >= 3) {
      last_state = reply.body[1];
      last_alarm = reply.body[2];
    }
    if (code != 0) return;
    if (type == MessageType::kHome) monitor.HomeTaken(now);
    if (type == MessageType::kStart) monitor.StartTaken(now);
    if (type == MessageType::kStop || type == MessageType::kReset) {
      if (plant.laser()) {
        FAIL() << "the laser is on in the tick a stop was acknowledged";
      }
      monitor.StopTaken(now);
      stops_acked_mid_cut += laser_on_before_step;
    }
    if (type == MessageType::kLoadTargets) {
      const uint8_t total = p.body[0], index = p.body[1], n = p.body[2];
      if (index == 0) monitor.TargetsLoaded(nullptr, 0);  // the old list is dropped
      if (index + n == total) {
        std::vector<Target> got;
        for (uint8_t i = 0; i < total; ++i) got.push_back(list[i]);
        monitor.TargetsLoaded(got.data(), total);
        ++loads_acked;
      }
    }
  }

  bool laser_on_before_step = false;

  void Step() {
    HostMoves();
    OperatorMoves();
    laser_on_before_step = plant.laser();
    machine->Step();
    for (int b = hal.from_controller().Pop(); b >= 0; b = hal.from_controller().Pop()) {
      if (auto reply = receiver.Feed(static_cast<uint8_t>(b))) {
        OnReply(*reply);
        if (::testing::Test::HasFatalFailure()) return;
      }
    }
    const char* broken = monitor.Check(plant, hal.NowMs());
    ASSERT_EQ(broken, nullptr) << "at " << hal.NowMs() << " ms";
    laser_ticks += plant.laser();
    hal.AdvanceTick();
    // Now and then the machine is power-cycled with new fruit on the table.
    if (u(rng) < 1e-5) {
      PowerUp(fruit);
      interlock_open = false;
      Boot();
      ++reboots;
    }
  }
};

void RunWalk(uint64_t seed, const Options& options, uint64_t steps) {
  Walk w(seed, options);
  w.hal.set_uart_bytes_per_tick(11);  // 115200 baud
  for (uint64_t i = 0; i < steps; ++i) {
    w.Step();
    if (::testing::Test::HasFatalFailure()) {
      ADD_FAILURE() << "step " << i;
      return;
    }
  }
  // The walk must have done what it claims, or it proved nothing.
  EXPECT_GT(w.laser_ticks, 20'000u);
  EXPECT_GT(w.bursts, 20u);
  EXPECT_GT(w.stops_acked_mid_cut, 5u);
  EXPECT_GT(w.writes_acked, 50u);
  EXPECT_GT(w.writes_refused, 50u);
  EXPECT_GT(w.refused_for_travel, 3u);
  EXPECT_GT(w.loads_acked, 50u);
  EXPECT_GT(w.glitches, 20u);
  EXPECT_GT(w.estops, 3u);
  ::testing::Test::RecordProperty("laser_ticks", static_cast<int>(w.laser_ticks));
  ::testing::Test::RecordProperty("bursts", static_cast<int>(w.bursts));
  ::testing::Test::RecordProperty("stops_acked_mid_cut", static_cast<int>(w.stops_acked_mid_cut));
  ::testing::Test::RecordProperty("writes_acked", static_cast<int>(w.writes_acked));
  ::testing::Test::RecordProperty("writes_refused", static_cast<int>(w.writes_refused));
  ::testing::Test::RecordProperty("reboots", static_cast<int>(w.reboots));
  std::printf(
      "walk %llu: %llu laser-on ticks, %llu bursts, %llu stops acked mid-cut, %llu writes acked, "
      "%llu refused (%llu for the travel), %llu target lists, %llu glitches, %llu e-stops, %llu "
      "reboots\n",
      static_cast<unsigned long long>(seed), static_cast<unsigned long long>(w.laser_ticks),
      static_cast<unsigned long long>(w.bursts),
      static_cast<unsigned long long>(w.stops_acked_mid_cut),
      static_cast<unsigned long long>(w.writes_acked),
      static_cast<unsigned long long>(w.writes_refused),
      static_cast<unsigned long long>(w.refused_for_travel),
      static_cast<unsigned long long>(w.loads_acked), static_cast<unsigned long long>(w.glitches),
      static_cast<unsigned long long>(w.estops), static_cast<unsigned long long>(w.reboots));
}

TEST(SafetyWalk, AMillionRandomTicksAgainstThePlantBreakNoRule) {
  RunWalk(20261215, Options{}, 1'000'000);
}

TEST(SafetyWalk, AMillionRandomTicksWithOverlapsBreakNoRule) {
  Options overlapped;
  overlapped.rehome_lens_while_moving = true;
  overlapped.descend_while_traversing = true;
  RunWalk(20261216, overlapped, 1'000'000);
}

}  // namespace
}  // namespace stemcut::controller
