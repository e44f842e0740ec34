// The firmware built for emulation under QEMU (lm3s6965evb): the controller
// runs exactly as on the board, but its HAL drives the plant model linked
// into the image instead of pins, and the parameter flash is RAM (QEMU does
// not emulate the part's flash controller).
//
//   harvest build (STEMCUT_FW_SERVE=0): program the exported parameters into
//     the store, boot from it, home, harvest the scene's fruit, report each
//     cycle on UART0, and exit through semihosting: 0 when every fruit was
//     harvested with the laser off at the end and the laser-safety
//     invariants held on every tick, 1 otherwise.
//   serve build (STEMCUT_FW_SERVE=1): boot from empty flash (defaults, a
//     visible fault), then serve the serial link on UART0 in real time, one
//     control tick per SysTick millisecond, through the same interrupt-driven
//     link driver as the board. UART1 carries the log and the plant's trace
//     (below), and takes the operator's actions on the plant.
//
// The serve build's UART1 trace: what a logic analyser on the machine would
// record, so a host-side checker can test the safety rules without asking
// the controller anything. One line per event, times in plant ms:
//   P <ms>                      power-up (boot done)
//   T <ms> L<0|1> S<deg> B<b0b1b2> I<0|1> A<0|1> <x> <y> <z>
//                               a change of the laser pin, the servo's actual
//                               angle (whole degrees), the beams, the
//                               interlock or the gantry being at rest; the
//                               gantry's position in 0.1 mm
//   X <ms> <hex>                bytes the controller handed to UART0 in that tick
//   F <ms> <crc32 hex>          the parameter flash changed: CRC-32 of all its bytes
// and plain log lines starting with a lower-case word. Bytes received on
// UART1: 'E' opens the e-stop chain, 'e' closes it, 'G' glitches the beams
// for 3 ms.
#include <cstdint>
#include <cstring>

#include "board.h"
#include "stemcut/controller/machine.h"
#include "stemcut/controller/param_store.h"
#include "stemcut/controller/text_line.h"
#include "stemcut/params/crc32.h"
#include "stemcut/plant/harvest.h"
#include "stemcut/plant/sim_hal.h"
#include "stemcut_scene.h"

namespace stemcut::firmware {
namespace {

using controller::TextLine;

constexpr size_t kFlashSector = 1024;
uint8_t g_flash_bytes[2 * kFlashSector];
plant::RamFlash g_flash(g_flash_bytes, sizeof g_flash_bytes, kFlashSector);
plant::Plant g_plant;

// The plant's HAL, with the serial link on the real UART0.
class EmuHal final : public controller::Hal {
 public:
  uint32_t NowMs() override { return sim_.NowMs(); }
  bool ReadPin(controller::Pin pin) override { return sim_.ReadPin(pin); }
  void SetLaser(bool on) override { sim_.SetLaser(on); }
  void SetLensStepRate(int32_t steps_per_s) override { sim_.SetLensStepRate(steps_per_s); }
  void SetServoAngle(float deg) override { sim_.SetServoAngle(deg); }
  void MoveGantry(const float target_mm[3]) override { sim_.MoveGantry(target_mm); }
#if STEMCUT_FW_SERVE
  // The serial link on UART0, through the board's link driver. QEMU's
  // UART sends at once, so at most a FIFO's worth (16 bytes) is taken per
  // tick, as the part's FIFO would at 115200 baud; what goes out is also
  // kept for the trace.
  int UartRead() override {
    return g_link_uart.Read();
  }
  size_t UartWrite(const uint8_t* data, size_t count) override {
    const size_t room = sizeof sent_ - sent_count_;
    const size_t taken = g_link_uart.Write(data, count < room ? count : room);
    for (size_t i = 0; i < taken; ++i) sent_[sent_count_++] = data[i];
    return taken;
  }
  // The bytes sent since the last call, for the trace.
  size_t TakeSent(const uint8_t** data) {
    *data = sent_;
    const size_t n = sent_count_;
    sent_count_ = 0;
    return n;
  }
#else
  // The harvest build's link is in memory (UART0 carries the report): the
  // plant HAL's queues, draining a FIFO's worth (16 bytes) per tick.
  int UartRead() override {
    return sim_.UartRead();
  }
  size_t UartWrite(const uint8_t* data, size_t count) override {
    return sim_.UartWrite(data, count);
  }
#endif
  controller::Flash& flash() override {
    return sim_.flash();
  }
  plant::SimHal& sim() {
    return sim_;
  }

 private:
  plant::SimHal sim_{g_plant, g_flash};
#if STEMCUT_FW_SERVE
  uint8_t sent_[16] = {};
  size_t sent_count_ = 0;
#endif
};

EmuHal g_hal;
controller::Machine g_machine(g_hal, scene::kOptions);

void Log(const Uart& uart, TextLine& line) {
  uart.PrintLine(line.c_str());
  line.Clear();
}

void LogParams(const Uart& uart, const char* what, const params::ParamSet& p) {
  static const char kHex[] = "0123456789abcdef";
  char provenance[2 * params::kProvenanceSize + 1];
  for (size_t i = 0; i < params::kProvenanceSize; ++i) {
    provenance[2 * i] = kHex[p.provenance[i] >> 4];
    provenance[2 * i + 1] = kHex[p.provenance[i] & 0xF];
  }
  provenance[2 * params::kProvenanceSize] = '\0';
  TextLine line;
  line.Text(what).Text(": spot ").U32(static_cast<uint32_t>(p.spot_diameter_mm * 1000.0f + 0.5f));
  line.Text(" um, on-time limit ")
      .U32(static_cast<uint32_t>(p.laser_on_time_limit_s * 1000.0f + 0.5f));
  line.Text(" ms, provenance ").Text(provenance);
  Log(uart, line);
}

void LogBoot(const Uart& uart) {
  const controller::LoadResult& b = g_machine.boot_params();
  TextLine line;
  if (b.fault) {
    line.Text("params: compiled-in defaults (no valid record in flash: fault)");
  } else {
    line.Text("params: slot ")
        .U32(static_cast<uint32_t>(b.source))
        .Text(", sequence ")
        .U32(b.sequence);
  }
  Log(uart, line);
  LogParams(uart, "params in use", g_machine.controller().params());
}

#if !STEMCUT_FW_SERVE
// The cost of each tick's Step() in SysTick counts (core clocks). Under
// `qemu -icount shift=0` one instruction takes 1 ns of virtual time, so at
// 50 MHz one count is 20 instructions. Kept apart: the tick that stores the
// set sent over the link, the harvesting ticks, and those with a reply in
// flight (bytes waiting in the transmit ring).
struct TickCost {
  uint32_t started = 0;
  uint32_t max_counts = 0;           // over every tick
  uint32_t store_counts = 0;         // the tick that stored a set
  uint32_t max_run_counts = 0;       // over the other ticks
  uint32_t max_inflight_counts = 0;  // over ticks with a reply in flight
  uint32_t inflight_ticks = 0;
  uint64_t sum_counts = 0;
  uint32_t ticks = 0;
  uint32_t flash_changes = 0;
  bool requested_mid_cut = false;
};

void StartTick(void* context) {
  static_cast<TickCost*>(context)->started = SysTickCount();
}

// Queues a request frame on the in-memory link.
void QueueRequest(controller::MessageType type, uint8_t seq, const uint8_t* body, size_t length) {
  controller::Message m;
  m.type = static_cast<uint8_t>(type);
  m.seq = seq;
  m.length = length;
  if (length) std::memcpy(m.body, body, length);
  uint8_t frame[controller::kMaxFrame];
  const size_t n = controller::EncodeFrame(m, frame);
  for (size_t i = 0; i < n; ++i) g_hal.sim().to_controller().Push(frame[i]);
}

void CheckTick(void* context, const controller::Machine& machine, const plant::Plant& plant,
               uint32_t) {
  auto* cost = static_cast<TickCost*>(context);
  const uint32_t end = SysTickCount();
  const uint32_t counts =
      cost->started >= end ? cost->started - end : cost->started + kSysTickReload + 1 - end;
  if (counts > cost->max_counts) cost->max_counts = counts;
  if (g_flash.changes() != cost->flash_changes) {
    cost->flash_changes = g_flash.changes();
    if (counts > cost->store_counts) cost->store_counts = counts;
  } else if (counts > cost->max_run_counts) {
    cost->max_run_counts = counts;
  }
  if (machine.tx_pending() > 0) {
    ++cost->inflight_ticks;
    if (counts > cost->max_inflight_counts) cost->max_inflight_counts = counts;
  }
  cost->sum_counts += counts;
  ++cost->ticks;
  // While the first cut is on, the host asks for the parameters and the
  // status: their replies (~90 bytes) drain over the next ticks of the cut.
  if (plant.laser() && !cost->requested_mid_cut) {
    cost->requested_mid_cut = true;
    QueueRequest(controller::MessageType::kReadParams, 2, nullptr, 0);
    QueueRequest(controller::MessageType::kStatus, 3, nullptr, 0);
  }
}

int Harvest() {
  TextLine line;
  kUart0.PrintLine("stemcut firmware: emulation build, plant model linked in");
  // Factory programming: the exported blob goes into the parameter store.
  params::ParamSet set;
  if (!params::Decode(scene::kParamsBlob, sizeof scene::kParamsBlob, &set).ok() ||
      !controller::SaveParams(g_flash, set)) {
    kUart0.PrintLine("error: the compiled-in parameter blob does not decode or store");
    return 1;
  }
  g_plant.Reset(scene::PlantConfig(), scene::kFruit, scene::kFruitCount, plant::FaultSpec{});
  g_hal.sim().set_uart_bytes_per_tick(16);  // a FIFO's worth per tick
  g_machine.Boot();
  LogBoot(kUart0);

  // The same set once more over the serial link, handled in a tick of its
  // own before the run: stored in the other slot, and that tick's cost kept.
  TickCost cost;
  cost.flash_changes = g_flash.changes();
  QueueRequest(controller::MessageType::kWriteParams, 1, scene::kParamsBlob,
               sizeof scene::kParamsBlob);
  StartTick(&cost);
  g_machine.Step();
  CheckTick(&cost, g_machine, g_plant, g_hal.NowMs());
  g_hal.sim().AdvanceTick();

  static plant::SafetyMonitor monitor(set);
  plant::HarvestOptions options;
  options.before_tick = &StartTick;
  options.on_tick = &CheckTick;
  options.context = &cost;
  options.monitor = &monitor;
  const uint32_t started = Millis();
  static plant::HarvestResult result;  // 1 KB: kept off the stack
  result = plant::RunHarvest(g_machine, g_hal.sim(), g_plant, scene::kFruit, scene::kFruitCount,
                             options);
  controller::FrameDecoder decoder;
  controller::Message reply;
  controller::Reply error;
  uint32_t replies = 0, write_code = 255, read_length = 0;
  for (int b = g_hal.sim().from_controller().Pop(); b >= 0;
       b = g_hal.sim().from_controller().Pop()) {
    if (decoder.Feed(static_cast<uint8_t>(b), &reply, &error) !=
        controller::FrameDecoder::Result::kMessage)
      continue;
    ++replies;
    if (reply.seq == 1) write_code = reply.body[0];
    if (reply.seq == 2) read_length = static_cast<uint32_t>(reply.length);
  }
  const controller::LoadResult stored = controller::LoadParams(g_flash);
  line.Text("link: write params reply ").U32(write_code).Text(", store now slot ");
  line.U32(static_cast<uint32_t>(stored.source)).Text(" sequence ").U32(stored.sequence);
  line.Text("; ")
      .U32(replies)
      .Text(" replies, read params ")
      .U32(read_length)
      .Text(" bytes mid-cut");
  Log(kUart0, line);
  for (uint32_t i = 0; i < result.cycles; ++i) {
    plant::FormatCycle(i, result.records[i], &line);
    Log(kUart0, line);
  }
  plant::FormatSummary(result, scene::kFruitCount, &line);
  Log(kUart0, line);
  line.Text("ticks: ").U32(result.end_ms).Text(" simulated ms in ").U32(Millis() - started);
  line.Text(" SysTick ms; safety violations ").U32(result.safety_violations);
  if (result.safety_violation) line.Text(" (").Text(result.safety_violation).Text(")");
  Log(kUart0, line);
  line.Text("tick cost: max ").U32(cost.max_counts).Text(", storing a set ").U32(cost.store_counts);
  line.Text(", harvesting max ").U32(cost.max_run_counts).Text(", with a reply in flight max ");
  line.U32(cost.max_inflight_counts).Text(" over ").U32(cost.inflight_ticks).Text(" ticks, mean ");
  line.U32(static_cast<uint32_t>(cost.sum_counts / (cost.ticks ? cost.ticks : 1)))
      .Text(" SysTick counts over ");
  line.U32(cost.ticks).Text(" ticks");
  Log(kUart0, line);
  const bool ok = result.harvested == scene::kFruitCount && !result.laser_on_at_end &&
                  result.safety_violations == 0 && write_code == 0 && stored.sequence == 2 &&
                  replies == 3 && read_length == 1 + params::BlobSize();
  return ok ? 0 : 1;
}

#else
// The plant's trace on UART1 (see the top of this file).
class Trace {
 public:
  void PowerUp(uint32_t now) {
    TextLine line;
    line.Text("P ").U32(now);
    Log(kUart1, line);
    flash_changes_ = g_flash.changes();
    Flash(now);
  }

  void Tick(uint32_t now) {
    const float* at = g_plant.gantry_mm();
    const float* v = g_plant.gantry_velocity_mm_s();
    bool rest = true;
    for (int a = 0; a < 3; ++a) rest = rest && v[a] < 1.0f && v[a] > -1.0f;
    const uint32_t servo = static_cast<uint32_t>(g_plant.servo_deg() + 0.5f);
    uint32_t beams = 0;
    beams |= g_plant.ReadPin(controller::Pin::kBeam0Broken) ? 4u : 0u;
    beams |= g_plant.ReadPin(controller::Pin::kBeam1Broken) ? 2u : 0u;
    beams |= g_plant.ReadPin(controller::Pin::kBeam2Broken) ? 1u : 0u;
    const bool laser = g_plant.laser(), interlock = g_plant.ReadPin(controller::Pin::kInterlockOk);
    if (first_ || laser != laser_ || servo != servo_ || beams != beams_ ||
        interlock != interlock_ || rest != rest_) {
      first_ = false;
      laser_ = laser;
      servo_ = servo;
      beams_ = beams;
      interlock_ = interlock;
      rest_ = rest;
      TextLine line;
      line.Text("T ").U32(now).Text(" L").U32(laser).Text(" S").U32(servo).Text(" B");
      line.U32(beams >> 2)
          .U32((beams >> 1) & 1u)
          .U32(beams & 1u)
          .Text(" I")
          .U32(interlock)
          .Text(" A")
          .U32(rest);
      for (int a = 0; a < 3; ++a) line.Text(" ").U32(static_cast<uint32_t>(at[a] * 10.0f + 0.5f));
      Log(kUart1, line);
    }
    const uint8_t* sent = nullptr;
    const size_t n = g_hal.TakeSent(&sent);
    if (n > 0) {
      static const char kHex[] = "0123456789abcdef";
      TextLine line;
      line.Text("X ").U32(now).Text(" ");
      char pair[3] = {0, 0, 0};
      for (size_t i = 0; i < n; ++i) {
        pair[0] = kHex[sent[i] >> 4];
        pair[1] = kHex[sent[i] & 0xF];
        line.Text(pair);
      }
      Log(kUart1, line);
    }
    if (g_flash.changes() != flash_changes_) {
      flash_changes_ = g_flash.changes();
      Flash(now);
    }
    for (uint32_t i = 0; i < scene::kFruitCount; ++i) {
      if (!g_plant.log(i).cut || cut_[i]) continue;
      cut_[i] = true;
      TextLine line;
      line.Text("C ").U32(now).Text(" ").U32(i);
      Log(kUart1, line);
    }
  }

 private:
  void Flash(uint32_t now) {
    static const char kHex[] = "0123456789abcdef";
    const uint32_t crc = params::Crc32(g_flash.bytes(), sizeof g_flash_bytes);
    char hex[9] = {};
    for (int i = 0; i < 8; ++i) hex[i] = kHex[(crc >> (28 - 4 * i)) & 0xF];
    TextLine line;
    line.Text("F ").U32(now).Text(" ").Text(hex);
    Log(kUart1, line);
  }

  bool first_ = true, laser_ = false, interlock_ = false, rest_ = false;
  uint32_t servo_ = 0, beams_ = 0, flash_changes_ = 0;
  bool cut_[scene::kFruitCount] = {};  // the stems already reported parted
};

// The operator's actions on the plant, from UART1.
void OperatorInput() {
  for (int b = kUart1.Get(); b >= 0; b = kUart1.Get()) {
    if (b == 'E') g_plant.SetInterlock(false);
    if (b == 'e') g_plant.SetInterlock(true);
    if (b == 'G') g_plant.GlitchBeams(3);
  }
}

[[noreturn]] void Serve() {
  kUart1.PrintLine("stemcut firmware: emulation build, serving the link on UART0");
  g_plant.Reset(scene::PlantConfig(), scene::kFruit, scene::kFruitCount, plant::FaultSpec{});
  g_machine.Boot();
  LogBoot(kUart1);
  static Trace trace;
  trace.PowerUp(g_hal.NowMs());
  params::ParamSet in_use = g_machine.controller().params();
  controller::State last_state = g_machine.controller().status().state;
  uint32_t rejected = 0, overruns = 0;
  for (;;) {
    WaitForTick();
    OperatorInput();
    g_machine.Step();
    trace.Tick(g_hal.NowMs());
    g_hal.sim().AdvanceTick();
    const params::ParamSet& p = g_machine.controller().params();
    if (std::memcmp(p.provenance, in_use.provenance, sizeof p.provenance) != 0 ||
        p.spot_diameter_mm != in_use.spot_diameter_mm ||
        p.laser_on_time_limit_s != in_use.laser_on_time_limit_s) {
      LogParams(kUart1, "params stored and in use", p);
      in_use = p;
    }
    if (g_machine.frames_rejected() != rejected) {
      rejected = g_machine.frames_rejected();
      TextLine line;
      line.Text("link: frame rejected (").U32(rejected).Text(" so far)");
      Log(kUart1, line);
    }
    if (g_link_uart.overruns() != overruns) {
      overruns = g_link_uart.overruns();
      TextLine line;
      line.Text("link: receive overrun (").U32(overruns).Text(" bytes lost so far)");
      Log(kUart1, line);
    }
    const controller::State state = g_machine.controller().status().state;
    if (state != last_state) {
      TextLine line;
      line.Text("state: ").Text(controller::ToString(state)).Text(", alarm ");
      line.U32(static_cast<uint32_t>(g_machine.controller().status().alarm));
      Log(kUart1, line);
      last_state = state;
    }
  }
}

#endif

}  // namespace

void EmergencyLaserOff() {
  g_plant.SetLaser(false);
}

}  // namespace stemcut::firmware

int main() {
  using namespace stemcut::firmware;
  kUart0.Init();
  kUart1.Init();
  g_link_uart.Init();
  InitClockAndSysTick();
#if STEMCUT_FW_SERVE
  Serve();
#else
  return Harvest();
#endif
}
