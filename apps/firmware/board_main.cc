// The board firmware: the controller on the LM3S6965's pins, one control
// tick per SysTick millisecond, the serial link on UART0. No plant model.
#include "board.h"
#include "board_hal.h"
#include "stemcut/controller/machine.h"

namespace stemcut::firmware {
namespace {
BoardHal g_hal;
controller::Machine g_machine(g_hal);
}  // namespace

void EmergencyLaserOff() {
  BoardLaserOff();
}

}  // namespace stemcut::firmware

int main() {
  using namespace stemcut::firmware;
  g_hal.Init();  // the laser line low first
  kUart0.Init();
  g_link_uart.Init();
  InitClockAndSysTick();
  g_machine.Boot();
  for (;;) {
    WaitForTick();
    g_machine.Step();
    g_hal.UpdateMotionAndFeedWatchdog();
  }
}
