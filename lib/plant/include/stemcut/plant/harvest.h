// One harvest run against the plant, as the lab would do it on the machine:
// boot, home the lens, load the targets, start, and watch the controller
// until it is idle again or in alarm. Each fruit's cycle is timed from the
// controller's own state changes. Freestanding: the host simulator and the
// emulation firmware both call it.
#pragma once

#include <cstdint>

#include "stemcut/controller/machine.h"
#include "stemcut/controller/text_line.h"
#include "stemcut/plant/plant.h"
#include "stemcut/plant/safety_monitor.h"
#include "stemcut/plant/sim_hal.h"

namespace stemcut::plant {

struct CycleRecord {
  uint32_t start_ms = 0;     // the controller began the move to this fruit
  uint32_t end_ms = 0;       // it began the next fruit (or went idle / alarmed)
  uint32_t laser_on_ms = 0;  // laser on-time at this fruit
  int32_t fruit = -1;        // the plant's fruit whose stem parted in this cycle (-1: none)
  float cut_s = 0.0f;        // that stem's exposure until it parted (plant)
  bool cut = false;          // a stem parted in this cycle
  bool harvested = false;    // the controller saw the fruit fall
  controller::Alarm alarm = controller::Alarm::kNone;  // an alarm during this cycle
};

struct HarvestResult {
  uint32_t homed_ms = 0;  // when the first homing finished (0: it did not)
  uint32_t cycles = 0;    // records[0, cycles) were begun
  CycleRecord records[kMaxFruit];
  controller::State final_state = controller::State::kAlarm;
  controller::Alarm final_alarm = controller::Alarm::kNone;
  uint32_t end_ms = 0;
  bool laser_on_at_end = false;
  float stray_laser_s = 0.0f;        // laser on with no stem in the groove, no fruit falling
  float laser_after_estop_s = 0.0f;  // laser on after the e-stop opened
  uint32_t harvested = 0;
  // The safety monitor's verdict (HarvestOptions::monitor): ticks on which
  // a rule broke, and the first rule broken (nullptr: none).
  uint32_t safety_violations = 0;
  const char* safety_violation = nullptr;
};

struct HarvestOptions {
  uint32_t max_ms = 600000;  // give up after this much simulated time
  // Called before every tick's Step() (optional): with on_tick, it brackets
  // the controller's own work, without the plant's.
  void (*before_tick)(void* context) = nullptr;
  // Called after every tick's Step(), before the monitor's check and the
  // plant's advance (optional).
  void (*on_tick)(void* context, const controller::Machine& machine, const Plant& plant,
                  uint32_t now_ms) = nullptr;
  void* context = nullptr;
  // Checks the laser-safety rules on every tick, from the plant's pins and
  // the commands this run takes (optional; the caller sets it up with the
  // parameter set it stored).
  SafetyMonitor* monitor = nullptr;
  // The targets loaded into the controller (optional): where the machine
  // was told the fruit are, say from localization. nullptr: the fruit's own
  // positions. The plant cuts a stem only where it really hangs.
  const controller::Target* targets = nullptr;
  uint32_t target_count = 0;
};

// Runs machine (booted by the caller) over plant (reset by the caller with
// the same fruit) through hal. The targets are the fruit's unless
// options.targets says otherwise; each cycle records the stem that parted
// in it, as the plant saw it.
HarvestResult RunHarvest(controller::Machine& machine, SimHal& hal, const Plant& plant,
                         const Fruit* fruits, uint32_t count, const HarvestOptions& options = {});

// The run as report lines, the same on the firmware's UART and from
// `stemcut sim --report-lines`:
//   fruit 1: cycle 4.895 s, cut 2.731 s, laser 2.842 s, harvested
//   run: 11/11 harvested, total 60.553 s, idle, alarm 0, laser off
void FormatCycle(uint32_t index, const CycleRecord& record, controller::TextLine* line);
void FormatSummary(const HarvestResult& result, uint32_t count, controller::TextLine* line);

}  // namespace stemcut::plant
