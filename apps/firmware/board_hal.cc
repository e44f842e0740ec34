#include "board_hal.h"

#include "board.h"
#include "stemcut/controller/config.h"
#include "stemcut/controller/motion.h"

namespace stemcut::firmware {

namespace {

volatile uint32_t& Reg(uintptr_t address) {
  return *reinterpret_cast<volatile uint32_t*>(address);
}

constexpr uintptr_t kPortB = 0x40005000u, kPortC = 0x40006000u, kPortD = 0x40007000u,
                    kPortF = 0x40025000u;
constexpr uintptr_t kGpioDir = 0x400, kGpioAfsel = 0x420, kGpioPur = 0x510, kGpioPdr = 0x514,
                    kGpioDen = 0x51C;
// Masked data access: only the pins in `mask` are read or written.
volatile uint32_t& GpioData(uintptr_t port, uint32_t mask) {
  return Reg(port + (mask << 2));
}

constexpr uintptr_t kRcgc0 = 0x400FE100u, kRcgc1 = 0x400FE104u, kRcgc2 = 0x400FE108u,
                    kRcc = 0x400FE060u;
constexpr uint32_t kLaserPin = 1u << 4;  // PC4

// Flash controller.
constexpr uintptr_t kFma = 0x400FD000u, kFmd = 0x400FD004u, kFmc = 0x400FD008u;
constexpr uint32_t kFmcKey = 0xA4420000u, kFmcWrite = 1u << 0, kFmcErase = 1u << 1;
constexpr uintptr_t kStoreBase = 256u * 1024u - 2u * 1024u;  // the last two pages

// PWM generator 0 (servo), clocked at 50 MHz / 64 = 781.25 kHz: 20 ms = 15625 counts.
constexpr uintptr_t kPwm = 0x40028000u;
constexpr uint32_t kPwmLoad = 15625u - 1u;
constexpr float kPwmCountsPerMs = 781.25f;

// Timer1A: the step generators' 40 kHz interrupt.
constexpr uintptr_t kTimer1 = 0x40031000u;
constexpr uint32_t kStepIsrHz = 40000u;
constexpr uintptr_t kNvicIser0 = 0xE000E100u;
constexpr uint32_t kTimer1AIrq = 21;

// Watchdog: resets the MCU (all pins inputs, the laser line pulled low) if
// the control loop stops: the first time-out (50 ms) raises its interrupt,
// the second resets. Its registers are locked (WDTLOCK) except for the
// moment the loop feeds it, so a stray write cannot stop it; a write to a
// locked register is ignored by the part.
constexpr uintptr_t kWatchdog = 0x40000000u;
constexpr uintptr_t kWdtLoad = 0x000, kWdtCtl = 0x008, kWdtIcr = 0x00C, kWdtLock = 0xC00;
constexpr uint32_t kWdtUnlockKey = 0x1ACCE551u;
constexpr uint32_t kWatchdogReload = 50000000u / 20u;

// A step generator: a phase accumulator advanced every interrupt; each wrap
// is one step pulse (high for one interrupt period).
struct StepChannel {
  volatile uint32_t increment = 0;  // 2^32 · rate / kStepIsrHz
  uint32_t phase = 0;
  uintptr_t port = 0;
  uint32_t step_pin = 0, dir_pin = 0;
};

StepChannel g_channels[4] = {
    {0, 0, kPortC, 1u << 5, 1u << 6},  // lens
    {0, 0, kPortD, 1u << 0, 1u << 3},  // x
    {0, 0, kPortD, 1u << 1, 1u << 4},  // y
    {0, 0, kPortD, 1u << 2, 1u << 5},  // z
};

void SetRate(StepChannel& c, float steps_per_s) {
  const bool forward = steps_per_s >= 0.0f;
  GpioData(c.port, c.dir_pin) = forward ? c.dir_pin : 0u;
  float rate = forward ? steps_per_s : -steps_per_s;
  const float max_rate = static_cast<float>(kStepIsrHz) / 2.0f;
  if (rate > max_rate) rate = max_rate;
  c.increment = static_cast<uint32_t>(rate * (4294967296.0f / static_cast<float>(kStepIsrHz)));
}

}  // namespace

extern "C" void Timer1A_Handler() {
  Reg(kTimer1 + 0x24) = 1;  // clear the time-out interrupt
  for (StepChannel& c : g_channels) {
    GpioData(c.port, c.step_pin) = 0;  // end the previous pulse
    const uint32_t before = c.phase;
    c.phase = before + c.increment;
    if (c.phase < before) GpioData(c.port, c.step_pin) = c.step_pin;
  }
}

void BoardLaserOff() {
  GpioData(kPortC, kLaserPin) = 0;
}

void BoardHal::Init() {
  Reg(kRcgc2) |= (1u << 1) | (1u << 2) | (1u << 3) | (1u << 5);  // GPIO B, C, D, F
  Reg(kPortC + kGpioDen) |= kLaserPin;
  Reg(kPortC + kGpioDir) |= kLaserPin;
  BoardLaserOff();
  // Outputs.
  Reg(kPortC + kGpioDen) |= (1u << 5) | (1u << 6);
  Reg(kPortC + kGpioDir) |= (1u << 5) | (1u << 6);
  Reg(kPortD + kGpioDen) |= 0x3Fu;
  Reg(kPortD + kGpioDir) |= 0x3Fu;
  // Inputs, pulled to their safe reading.
  Reg(kPortB + kGpioDir) &= ~0x3Fu;
  Reg(kPortB + kGpioDen) |= 0x3Fu;
  Reg(kPortB + kGpioPdr) |= (1u << 0) | (1u << 4) | (1u << 5);
  Reg(kPortB + kGpioPur) |= (1u << 1) | (1u << 2) | (1u << 3);
  // Servo PWM on PF0.
  Reg(kRcgc0) |= 1u << 20;
  Reg(kRcc) = (Reg(kRcc) & ~(0x7u << 17)) | (1u << 20) | (0x5u << 17);  // PWM clock = system / 64
  Reg(kPortF + kGpioAfsel) |= 1u;
  Reg(kPortF + kGpioDen) |= 1u;
  Reg(kPwm + 0x040) = 0;  // generator 0: count down
  Reg(kPwm + 0x050) = kPwmLoad;
  Reg(kPwm + 0x060) = 0x8C;  // high at load, low at compare A
  Reg(kPwm + 0x040) = 1;
  Reg(kPwm + 0x008) = 1;  // PWM0 output on
  SetServoAngle(90.0f);
  // Step timer.
  Reg(kRcgc1) |= 1u << 17;  // Timer1
  Reg(kTimer1 + 0x00C) = 0;
  Reg(kTimer1 + 0x000) = 0;  // 32-bit
  Reg(kTimer1 + 0x004) = 2;  // periodic
  Reg(kTimer1 + 0x028) = 50000000u / kStepIsrHz - 1u;
  Reg(kTimer1 + 0x018) = 1;  // time-out interrupt
  Reg(kNvicIser0) = 1u << kTimer1AIrq;
  Reg(kTimer1 + 0x00C) = 1;
  // Watchdog, last: from here on the loop must run.
  Reg(kRcgc0) |= 1u << 3;
  Reg(kWatchdog + kWdtLock) = kWdtUnlockKey;
  Reg(kWatchdog + kWdtLoad) = kWatchdogReload;
  Reg(kWatchdog + kWdtCtl) = 0x3;  // interrupt and reset
  Reg(kWatchdog + kWdtLock) = 0;   // any other value locks it
}

uint32_t BoardHal::NowMs() {
  return Millis();
}

bool BoardHal::ReadPin(controller::Pin pin) {
  const uint32_t bit = 1u << static_cast<uint32_t>(pin);  // Pin order = PB0..PB5
  if (pin == controller::Pin::kGantryInPosition) {
    bool at_target = true;
    for (int a = 0; a < 3; ++a)
      at_target = at_target && profile_mm_[a] == target_mm_[a] && velocity_mm_s_[a] == 0.0f;
    return at_target && GpioData(kPortB, bit) != 0;
  }
  return GpioData(kPortB, bit) != 0;
}

void BoardHal::SetLaser(bool on) {
  GpioData(kPortC, kLaserPin) = on ? kLaserPin : 0u;
}

void BoardHal::SetLensStepRate(int32_t steps_per_s) {
  SetRate(g_channels[0], static_cast<float>(steps_per_s));
}

void BoardHal::SetServoAngle(float deg) {
  const float pulse_ms = 1.0f + deg / 180.0f;
  Reg(kPwm + 0x058) = kPwmLoad - static_cast<uint32_t>(pulse_ms * kPwmCountsPerMs);
}

void BoardHal::MoveGantry(const float target_mm[3]) {
  for (int a = 0; a < 3; ++a) target_mm_[a] = target_mm[a];
}

void BoardHal::UpdateMotionAndFeedWatchdog() {
  const float dt_s = static_cast<float>(controller::config::kTickMs) / 1000.0f;
  for (int a = 0; a < 3; ++a) {
    const controller::AxisLimits limits{controller::config::kGantryMaxSpeedMmS[a],
                                        controller::config::kGantryMaxAccelMmS2[a]};
    controller::StepToward(limits, target_mm_[a], dt_s, &profile_mm_[a], &velocity_mm_s_[a]);
    SetRate(g_channels[1 + a], velocity_mm_s_[a] * controller::config::kGantryStepsPerMm);
  }
#if !STEMCUT_FW_NO_WATCHDOG_FEED  // a test build that must be reset by the watchdog
  // Feed: unlock, clear the time-out (which reloads the counter), lock again.
  Reg(kWatchdog + kWdtLock) = kWdtUnlockKey;
  Reg(kWatchdog + kWdtIcr) = 1;
  Reg(kWatchdog + kWdtLock) = 0;
#endif
}

int BoardHal::UartRead() {
  return g_link_uart.Read();
}

size_t BoardHal::UartWrite(const uint8_t* data, size_t count) {
  return g_link_uart.Write(data, count);
}

bool InternalFlash::Read(size_t offset, uint8_t* out, size_t count) {
  if (offset > size() || count > size() - offset) return false;
  const auto* bytes = reinterpret_cast<const volatile uint8_t*>(kStoreBase + offset);
  for (size_t i = 0; i < count; ++i) out[i] = bytes[i];
  return true;
}

bool InternalFlash::Write(size_t offset, const uint8_t* data, size_t count) {
  if (offset > size() || count > size() - offset) return false;
  // The part programs 32-bit words; bytes outside `data` are written as 0xFF
  // (programming only clears bits, so they keep their value).
  for (size_t i = 0; i < count;) {
    const uintptr_t address = kStoreBase + offset + i;
    const uintptr_t word = address & ~uintptr_t{3};
    uint32_t value = 0xFFFFFFFFu;
    for (; i < count && (kStoreBase + offset + i) - word < 4; ++i) {
      const uint32_t shift = 8u * static_cast<uint32_t>((kStoreBase + offset + i) - word);
      value &= ~(0xFFu << shift) | (static_cast<uint32_t>(data[i]) << shift);
    }
    Reg(kFma) = word;
    Reg(kFmd) = value;
    Reg(kFmc) = kFmcKey | kFmcWrite;
    while (Reg(kFmc) & kFmcWrite) {
    }
  }
  return true;
}

bool InternalFlash::Erase(size_t offset) {
  if (offset % sector_size() != 0 || offset >= size()) return false;
  Reg(kFma) = kStoreBase + offset;
  Reg(kFmc) = kFmcKey | kFmcErase;
  while (Reg(kFmc) & kFmcErase) {
  }
  return true;
}

}  // namespace stemcut::firmware
