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
//     control tick per SysTick millisecond, logging on UART1.
#include <cstdint>
#include <cstring>

#include "board.h"
#include "stemcut/controller/machine.h"
#include "stemcut/controller/param_store.h"
#include "stemcut/controller/text_line.h"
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
  // The serial link: UART0, or (harvest build) a frame queued in memory,
  // with its reply kept for the report instead of going out as binary.
  int UartRead() override { return queued_in_.size() ? queued_in_.Pop() : kUart0.Get(); }
  void UartWrite(const uint8_t* data, size_t count) override {
    for (size_t i = 0; i < count; ++i) {
      if (capture_) replies_.Push(data[i]);
      else kUart0.Put(data[i]);
    }
  }
  void QueueFrame(const uint8_t* frame, size_t n) {
    capture_ = true;
    for (size_t i = 0; i < n; ++i) queued_in_.Push(frame[i]);
  }
  plant::ByteQueue& replies() { return replies_; }
  controller::Flash& flash() override { return sim_.flash(); }
  plant::SimHal& sim() { return sim_; }

 private:
  plant::SimHal sim_{g_plant, g_flash};
  plant::ByteQueue queued_in_, replies_;
  bool capture_ = false;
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
  line.Text(" um, on-time limit ").U32(static_cast<uint32_t>(p.laser_on_time_limit_s * 1000.0f + 0.5f));
  line.Text(" ms, provenance ").Text(provenance);
  Log(uart, line);
}

void LogBoot(const Uart& uart) {
  const controller::LoadResult& b = g_machine.boot_params();
  TextLine line;
  if (b.fault) {
    line.Text("params: compiled-in defaults (no valid record in flash: fault)");
  } else {
    line.Text("params: slot ").U32(static_cast<uint32_t>(b.source)).Text(", sequence ").U32(b.sequence);
  }
  Log(uart, line);
  LogParams(uart, "params in use", g_machine.controller().params());
}

#if !STEMCUT_FW_SERVE
// The laser-safety invariants against the plant's own pins, every tick, and
// the cost of each tick's Step() in SysTick counts (core clocks). Under
// `qemu -icount shift=0` one instruction takes 1 ns of virtual time, so at
// 50 MHz one count is 20 instructions.
struct SafetyCheck {
  uint32_t violations = 0;
  uint32_t started = 0;
  uint32_t max_counts = 0;      // over every tick
  uint32_t max_run_counts = 0;  // over the ticks after the first (which stores the set sent over the link)
  uint64_t sum_counts = 0;
  uint32_t ticks = 0;
};

void StartTick(void* context) { static_cast<SafetyCheck*>(context)->started = SysTickCount(); }

void CheckTick(void* context, const controller::Machine& machine, const plant::Plant& plant, uint32_t now) {
  auto* check = static_cast<SafetyCheck*>(context);
  const uint32_t end = SysTickCount();
  const uint32_t counts = check->started >= end ? check->started - end : check->started + kSysTickReload + 1 - end;
  if (counts > check->max_counts) check->max_counts = counts;
  if (check->ticks > 0 && counts > check->max_run_counts) check->max_run_counts = counts;
  check->sum_counts += counts;
  ++check->ticks;
  if (plant::LaserSafetyViolation(machine, plant, now) != nullptr) ++check->violations;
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
  g_machine.Boot();
  LogBoot(kUart0);

  // The same set once more over the serial link, handled in the first tick
  // of the run: stored in the other slot, and the costliest tick measured.
  controller::Message write;
  write.type = static_cast<uint8_t>(controller::MessageType::kWriteParams);
  write.seq = 1;
  write.length = sizeof scene::kParamsBlob;
  std::memcpy(write.body, scene::kParamsBlob, sizeof scene::kParamsBlob);
  uint8_t frame[controller::kMaxFrame];
  g_hal.QueueFrame(frame, controller::EncodeFrame(write, frame));

  SafetyCheck check;
  plant::HarvestOptions options;
  options.before_tick = &StartTick;
  options.on_tick = &CheckTick;
  options.context = &check;
  const uint32_t started = Millis();
  static plant::HarvestResult result;  // 1 KB: kept off the stack
  result = plant::RunHarvest(g_machine, g_hal.sim(), g_plant, scene::kFruit, scene::kFruitCount, options);
  controller::FrameDecoder decoder;
  controller::Message reply;
  controller::Reply error;
  bool replied = false;
  for (int b = g_hal.replies().Pop(); b >= 0 && !replied; b = g_hal.replies().Pop()) {
    replied = decoder.Feed(static_cast<uint8_t>(b), &reply, &error) == controller::FrameDecoder::Result::kMessage;
  }
  const controller::LoadResult stored = controller::LoadParams(g_flash);
  line.Text("link: write params reply ").U32(replied ? reply.body[0] : 255u).Text(", store now slot ");
  line.U32(static_cast<uint32_t>(stored.source)).Text(" sequence ").U32(stored.sequence);
  Log(kUart0, line);
  for (uint32_t i = 0; i < result.cycles; ++i) {
    plant::FormatCycle(i, result.records[i], &line);
    Log(kUart0, line);
  }
  plant::FormatSummary(result, scene::kFruitCount, &line);
  Log(kUart0, line);
  line.Text("ticks: ").U32(result.end_ms).Text(" simulated ms in ").U32(Millis() - started);
  line.Text(" SysTick ms; safety violations ").U32(check.violations);
  Log(kUart0, line);
  line.Text("tick cost: max ").U32(check.max_counts).Text(" (storing a set), max ").U32(check.max_run_counts);
  line.Text(" harvesting, mean ");
  line.U32(static_cast<uint32_t>(check.sum_counts / (check.ticks ? check.ticks : 1))).Text(" SysTick counts over ");
  line.U32(check.ticks).Text(" ticks");
  Log(kUart0, line);
  const bool ok = result.harvested == scene::kFruitCount && !result.laser_on_at_end && check.violations == 0 &&
                  replied && reply.body[0] == 0 && stored.sequence == 2;
  return ok ? 0 : 1;
}

#else
[[noreturn]] void Serve() {
  kUart1.PrintLine("stemcut firmware: emulation build, serving the link on UART0");
  g_plant.Reset(scene::PlantConfig(), scene::kFruit, scene::kFruitCount, plant::FaultSpec{});
  g_machine.Boot();
  LogBoot(kUart1);
  params::ParamSet in_use = g_machine.controller().params();
  controller::State last_state = g_machine.controller().status().state;
  uint32_t rejected = 0;
  for (;;) {
    WaitForTick();
    g_machine.Step();
    g_hal.sim().AdvanceTick();
    const params::ParamSet& p = g_machine.controller().params();
    if (std::memcmp(p.provenance, in_use.provenance, sizeof p.provenance) != 0 ||
        p.spot_diameter_mm != in_use.spot_diameter_mm || p.laser_on_time_limit_s != in_use.laser_on_time_limit_s) {
      LogParams(kUart1, "params stored and in use", p);
      in_use = p;
    }
    if (g_machine.frames_rejected() != rejected) {
      rejected = g_machine.frames_rejected();
      TextLine line;
      line.Text("link: frame rejected (").U32(rejected).Text(" so far)");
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

void EmergencyLaserOff() { g_plant.SetLaser(false); }

}  // namespace stemcut::firmware

int main() {
  using namespace stemcut::firmware;
  kUart0.Init();
  kUart1.Init();
  InitClockAndSysTick();
#if STEMCUT_FW_SERVE
  Serve();
#else
  return Harvest();
#endif
}
