// The LM3S6965's peripherals the firmware uses, at register level: UART0/1
// (PL011), SysTick, GPIO (PL061), and semihosting for the exit status under
// emulation. Only what the firmware needs; no vendor library.
#pragma once

#include <cstddef>
#include <cstdint>

namespace stemcut::firmware {

// UART, polled. UART0 at 0x4000C000 carries the link (or the harvest report);
// UART1 at 0x4000D000 carries the log.
class Uart {
 public:
  explicit constexpr Uart(uintptr_t base) : base_(base) {}
  void Init() const;
  void Put(uint8_t byte) const;
  void Write(const uint8_t* data, size_t count) const;
  void Print(const char* text) const;
  void PrintLine(const char* text) const;  // text and a newline
  int Get() const;                         // -1 when the receive FIFO is empty

 private:
  uintptr_t base_;
};

inline constexpr Uart kUart0{0x4000C000u};
inline constexpr Uart kUart1{0x4000D000u};

// The serial link on UART0, without waiting on either side: the receive
// interrupt (and, on the part, the receive time-out) moves every byte from
// the 16-byte FIFO into a ring, so a long tick cannot overrun the FIFO; a
// write hands over only what the transmit FIFO takes now.
class LinkUart {
 public:
  static constexpr uint32_t kRingSize = 512;  // a power of two
  void Init();                                // after kUart0.Init(): enables the receive interrupts
  int Read();                                 // the next received byte, or -1
  size_t Write(const uint8_t* data, size_t count);
  // Bytes lost: the ring was full, or the FIFO overran before the interrupt ran.
  uint32_t overruns() const { return overruns_; }
  void OnInterrupt();

 private:
  uint8_t ring_[kRingSize] = {};
  volatile uint32_t head_ = 0;  // written by the interrupt
  volatile uint32_t tail_ = 0;  // written by the main loop
  volatile uint32_t overruns_ = 0;
};
extern LinkUart g_link_uart;

// SysTick: a 1 kHz interrupt counting milliseconds (the core clock from
// the PLL at 50 MHz).
void InitClockAndSysTick();
uint32_t Millis();
// SysTick's current count (counts down from kSysTickReload at the core clock).
uint32_t SysTickCount();
inline constexpr uint32_t kCoreClockHz = 50000000u;
inline constexpr uint32_t kSysTickReload = kCoreClockHz / 1000u - 1u;
// Waits for the next SysTick interrupt (wfi).
void WaitForTick();

// Semihosting SYS_EXIT_EXTENDED: ends the emulation with `status`.
[[noreturn]] void Exit(uint32_t status);

}  // namespace stemcut::firmware
