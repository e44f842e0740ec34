#include "board.h"

namespace stemcut::firmware {

namespace {

volatile uint32_t& Reg(uintptr_t address) {
  return *reinterpret_cast<volatile uint32_t*>(address);
}

// PL011 registers.
constexpr uintptr_t kDr = 0x000, kRsr = 0x004, kFr = 0x018, kIbrd = 0x024, kFbrd = 0x028,
                    kLcrh = 0x02C, kCr = 0x030, kImsc = 0x038, kIcr = 0x044;
constexpr uint32_t kFrTxff = 1u << 5, kFrRxfe = 1u << 4;
constexpr uint32_t kIntRx = 1u << 4, kIntRt = 1u << 6, kIntOe = 1u << 10;
constexpr uintptr_t kUart0Base = 0x4000C000u;
constexpr uintptr_t kNvicIser0 = 0xE000E100u;
constexpr uint32_t kUart0Irq = 5;

// System control: clock gating and the PLL.
constexpr uintptr_t kRcc = 0x400FE060u, kRcgc1 = 0x400FE104u;
// SysTick.
constexpr uintptr_t kSystCsr = 0xE000E010u, kSystRvr = 0xE000E014u, kSystCvr = 0xE000E018u;

volatile uint32_t g_millis = 0;

}  // namespace

void Uart::Init() const {
  Reg(kRcgc1) |= 0x3u;  // clocks to UART0 and UART1
  Reg(base_ + kCr) = 0;
  Reg(base_ + kIbrd) = 27;  // 115200 baud from 50 MHz: 50e6 / (16 · 115200) = 27.13
  Reg(base_ + kFbrd) = 8;
  Reg(base_ + kLcrh) = 0x70;  // 8 data bits, FIFOs on
  Reg(base_ + kCr) = 0x301;   // UART, transmit and receive enabled
}

void Uart::Put(uint8_t byte) const {
  while (Reg(base_ + kFr) & kFrTxff) {
  }
  Reg(base_ + kDr) = byte;
}

void Uart::Write(const uint8_t* data, size_t count) const {
  for (size_t i = 0; i < count; ++i) Put(data[i]);
}

void Uart::Print(const char* text) const {
  while (*text) Put(static_cast<uint8_t>(*text++));
}

void Uart::PrintLine(const char* text) const {
  Print(text);
  Put('\n');
}

int Uart::Get() const {
  if (Reg(base_ + kFr) & kFrRxfe) return -1;
  return static_cast<int>(Reg(base_ + kDr) & 0xFF);
}

LinkUart g_link_uart;

void LinkUart::Init() {
  Reg(kUart0Base + kIcr) = 0x7FF;
  Reg(kUart0Base + kImsc) = kIntRx | kIntRt | kIntOe;
  Reg(kNvicIser0) = 1u << kUart0Irq;
}

void LinkUart::OnInterrupt() {
  while (!(Reg(kUart0Base + kFr) & kFrRxfe)) {
    const uint32_t data = Reg(kUart0Base + kDr);
    if (data & 0xF00u) {  // framing, parity, break or overrun flags with this byte
      Reg(kUart0Base + kRsr) = 0;
      overruns_ = overruns_ + 1;
    }
    const uint32_t head = head_;
    if (head - tail_ < kRingSize) {
      ring_[head & (kRingSize - 1)] = static_cast<uint8_t>(data);
      head_ = head + 1;
    } else {
      overruns_ = overruns_ + 1;
    }
  }
  Reg(kUart0Base + kIcr) = kIntRx | kIntRt | kIntOe;
}

int LinkUart::Read() {
  const uint32_t tail = tail_;
  if (tail == head_) return -1;
  const uint8_t byte = ring_[tail & (kRingSize - 1)];
  tail_ = tail + 1;
  return byte;
}

size_t LinkUart::Write(const uint8_t* data, size_t count) {
  size_t i = 0;
  while (i < count && !(Reg(kUart0Base + kFr) & kFrTxff)) Reg(kUart0Base + kDr) = data[i++];
  return i;
}

extern "C" void UART0_Handler() {
  g_link_uart.OnInterrupt();
}

void InitClockAndSysTick() {
  // RCC: main oscillator 8 MHz crystal, PLL on, SYSDIV /4 → 50 MHz.
  Reg(kRcc) = (Reg(kRcc) & ~((0xFu << 23) | (1u << 11) | (1u << 13))) | (0x3u << 23) | (1u << 22);
  Reg(kSystRvr) = kSysTickReload;
  Reg(kSystCvr) = 0;
  Reg(kSystCsr) = 0x7;  // core clock, interrupt, enabled
}

uint32_t Millis() {
  return g_millis;
}

uint32_t SysTickCount() {
  return Reg(kSystCvr);
}

void WaitForTick() {
  const uint32_t now = g_millis;
  while (g_millis == now) __asm volatile("wfi");
}

[[noreturn]] void Exit(uint32_t status) {
  // ADP_Stopped_ApplicationExit with the status as its subcode.
  uint32_t block[2] = {0x20026u, status};
  register uint32_t r0 __asm("r0") = 0x20;  // SYS_EXIT_EXTENDED
  register uint32_t* r1 __asm("r1") = block;
  __asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  for (;;) {
  }
}

extern "C" void SysTick_Handler() {
  g_millis = g_millis + 1;
}

}  // namespace stemcut::firmware
