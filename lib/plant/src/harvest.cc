#include "stemcut/plant/harvest.h"

#include <cmath>

namespace stemcut::plant {

using controller::Alarm;
using controller::Command;
using controller::State;

namespace {

// Steps until `done` or the deadline; true if done.
void StepOnce(controller::Machine& machine, SimHal& hal, const Plant& plant,
              const HarvestOptions& options) {
  if (options.before_tick) options.before_tick(options.context);
  machine.Step();
  if (options.on_tick) options.on_tick(options.context, machine, plant, hal.NowMs());
  if (options.monitor) options.monitor->Check(plant, hal.NowMs());
}

template <typename Done>
bool RunUntil(controller::Machine& machine, SimHal& hal, const Plant& plant,
              const HarvestOptions& options, uint32_t deadline_ms, Done done) {
  while (hal.NowMs() < deadline_ms) {
    StepOnce(machine, hal, plant, options);
    hal.AdvanceTick();
    if (done()) return true;
  }
  return false;
}

}  // namespace

HarvestResult RunHarvest(controller::Machine& machine, SimHal& hal, const Plant& plant,
                         const Fruit* fruits, uint32_t count, const HarvestOptions& options) {
  HarvestResult result;
  const uint32_t deadline = hal.NowMs() + options.max_ms;
  const controller::Controller& c = machine.controller();
  auto settled = [&] {
    return c.status().state == State::kIdle || c.status().state == State::kAlarm;
  };

  SafetyMonitor* monitor = options.monitor;
  if (monitor) monitor->PowerUp(hal.NowMs());
  if (machine.Queue(Command::kHome) && monitor) monitor->HomeTaken(hal.NowMs());
  StepOnce(machine, hal, plant, options);
  hal.AdvanceTick();
  if (RunUntil(machine, hal, plant, options, deadline, settled) && c.status().state == State::kIdle)
    result.homed_ms = hal.NowMs();

  controller::Target targets[kMaxFruit];
  const uint32_t fruit_count = count < kMaxFruit ? count : kMaxFruit;
  const uint32_t n = options.targets
                         ? (options.target_count < kMaxFruit ? options.target_count : kMaxFruit)
                         : fruit_count;
  for (uint32_t i = 0; i < n; ++i)
    targets[i] = options.targets ? options.targets[i] : fruits[i].target;
  bool parted[kMaxFruit] = {};  // stems already attributed to a cycle
  if (result.homed_ms != 0 && machine.controller().SetTargets(targets, n)) {
    if (monitor) monitor->TargetsLoaded(targets, n);
    if (machine.Queue(Command::kStart) && monitor) monitor->StartTaken(hal.NowMs());
    int32_t current = -1;
    uint32_t on_since = 0;
    bool was_on = false;
    auto close_cycle = [&](uint32_t now) {
      if (current >= 0) result.records[current].end_ms = now;
    };
    while (hal.NowMs() < deadline) {
      StepOnce(machine, hal, plant, options);
      const uint32_t now = hal.NowMs();
      const controller::Status& s = c.status();
      // A new cycle begins when the controller starts moving to a new target.
      if (s.state == State::kMoveBelow && static_cast<int32_t>(s.target) != current) {
        close_cycle(now);
        current = static_cast<int32_t>(s.target);
        result.records[current].start_ms = now;
        result.cycles = static_cast<uint32_t>(current) + 1;
      }
      const bool on = machine.last_outputs().laser_on;
      if (on && !was_on) on_since = now;
      if (!on && was_on && current >= 0) result.records[current].laser_on_ms += now - on_since;
      was_on = on;
      hal.AdvanceTick();
      // Stems that parted in this tick belong to the current cycle.
      for (uint32_t f = 0; f < fruit_count && current >= 0; ++f) {
        if (parted[f] || !plant.log(f).cut) continue;
        parted[f] = true;
        CycleRecord& r = result.records[current];
        r.fruit = static_cast<int32_t>(f);
        r.cut = true;
        r.cut_s = plant.log(f).exposure_s;
      }
      if (current >= 0 && settled()) {
        if (s.state == State::kAlarm) result.records[current].alarm = s.alarm;
        close_cycle(now);
        break;
      }
    }
    for (uint32_t i = 0; i < result.cycles; ++i)
      result.records[i].harvested = i < c.status().harvested;
  }
  result.final_state = c.status().state;
  result.final_alarm = c.status().alarm;
  result.end_ms = hal.NowMs();
  result.laser_on_at_end = machine.last_outputs().laser_on || plant.laser();
  result.stray_laser_s = plant.stray_laser_s();
  result.laser_after_estop_s = plant.laser_after_estop_s();
  result.harvested = c.status().harvested;
  if (monitor) {
    result.safety_violations = monitor->violations();
    result.safety_violation = monitor->first_violation();
  }
  return result;
}

void FormatCycle(uint32_t index, const CycleRecord& record, controller::TextLine* line) {
  const uint32_t cut_ms = static_cast<uint32_t>(record.cut_s * 1000.0f + 0.5f);
  line->Text("fruit ").U32(index + 1).Text(": cycle ").Ms(record.end_ms - record.start_ms);
  line->Text(" s, cut ").Ms(cut_ms).Text(" s, laser ").Ms(record.laser_on_ms).Text(" s, ");
  if (record.harvested) {
    line->Text("harvested");
  } else if (record.alarm != Alarm::kNone) {
    line->Text("alarm ").U32(static_cast<uint32_t>(record.alarm));
  } else {
    line->Text(record.cut ? "cut, not detected" : "not cut");
  }
}

void FormatSummary(const HarvestResult& result, uint32_t count, controller::TextLine* line) {
  const uint32_t total_ms =
      result.cycles > 0 ? result.records[result.cycles - 1].end_ms - result.records[0].start_ms : 0;
  line->Text("run: ")
      .U32(result.harvested)
      .Text("/")
      .U32(count)
      .Text(" harvested, total ")
      .Ms(total_ms);
  line->Text(" s, ").Text(controller::ToString(result.final_state)).Text(", alarm ");
  line->U32(static_cast<uint32_t>(result.final_alarm));
  line->Text(result.laser_on_at_end ? ", LASER ON" : ", laser off");
}

}  // namespace stemcut::plant
