// Reset and exception entry for the Cortex-M3: the vector table, copying
// .data and zeroing .bss, running the static constructors (walking
// __init_array ourselves, so no _init/_fini from a C runtime is needed), and
// main. Every fault handler turns the laser off before anything else.
#include <cstdint>

#include "board.h"

extern "C" {
extern uint32_t _data_load, _data_start, _data_end, _bss_start, _bss_end, _stack_top;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int main();
void SysTick_Handler();
}

namespace stemcut::firmware {
// Each firmware main defines it: drive the laser enable line low, at once.
void EmergencyLaserOff();
}  // namespace stemcut::firmware

extern "C" [[noreturn]] void Reset_Handler() {
  const uint32_t* from = &_data_load;
  for (uint32_t* to = &_data_start; to < &_data_end;) *to++ = *from++;
  for (uint32_t* p = &_bss_start; p < &_bss_end;) *p++ = 0;
  for (void (**ctor)() = __init_array_start; ctor < __init_array_end; ++ctor) (*ctor)();
  const int status = main();
  stemcut::firmware::EmergencyLaserOff();
  stemcut::firmware::Exit(static_cast<uint32_t>(status));
}

// Hard fault, NMI, and any other exception: laser off, then stop with a
// status that names a fault (0x80 | exception number).
// On the board (no debugger to take a semihosting call) it waits, laser
// off, for the watchdog to reset the MCU.
extern "C" [[noreturn]] void Fault_Handler() {
  stemcut::firmware::EmergencyLaserOff();
#if STEMCUT_FW_BOARD
  for (;;) {
  }
#else
  uint32_t ipsr;
  __asm volatile("mrs %0, ipsr" : "=r"(ipsr));
  stemcut::firmware::Exit(0x80u | (ipsr & 0x1FFu));
#endif
}

// Interrupts a build does not use end in Fault_Handler.
extern "C" [[noreturn]] void Timer1A_Handler() __attribute__((weak, alias("Fault_Handler")));
extern "C" [[noreturn]] void UART0_Handler() __attribute__((weak, alias("Fault_Handler")));

// A pure virtual call can only be a bug: treat it as a fault.
extern "C" [[noreturn]] void __cxa_pure_virtual() {
  Fault_Handler();
}

using Vector = void (*)();

__attribute__((section(".vectors"), used)) const Vector kVectors[16 + 22] = {
    reinterpret_cast<Vector>(&_stack_top), Reset_Handler,
    Fault_Handler,  // NMI
    Fault_Handler,  // HardFault
    Fault_Handler,  // MemManage
    Fault_Handler,  // BusFault
    Fault_Handler,  // UsageFault
    nullptr, nullptr, nullptr, nullptr,
    Fault_Handler,  // SVCall
    Fault_Handler,  // DebugMonitor
    nullptr,
    Fault_Handler,  // PendSV
    SysTick_Handler,
    // External interrupts 0–20 (GPIO, UART, SSI, I2C, PWM, QEI, ADC, watchdog, Timer0): only UART0's is enabled.
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    UART0_Handler,  // 5: the serial link's receive interrupt
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, Fault_Handler, Fault_Handler,
    Timer1A_Handler,  // 21: the board build's step generators
};
