// The laser-safety rules of controller.h, checked from outside the
// controller: against what the plant sees on its pins (the laser enable,
// the servo's actual angle, the interlock and beam inputs, the gantry's pose)
// and what the operator knows was acknowledged (the parameter set in use,
// the targets loaded, home/start/stop/reset taken). It never asks the
// controller anything, so a controller that breaks a rule cannot also hide
// it. Used by the simulator, the emulation firmware and the tests.
//
// Rules, as observed (numbers as in controller.h):
//   S1 laser on: the gantry rests (< 1 mm/s) within 1 mm of a loaded
//      target's cut pose (x, y − kRetractMm, z_top + approach_above);
//   S2 laser on: the servo's actual angle is within 1° of trapper_closed_deg
//      and has been for kMinClosedBeforeLaserMs;
//   S3 laser on: the interlock input reads ok in this tick;
//   S4 laser on: less than laser_on_time_limit_s since the laser first came
//      on at this pose (glitch gaps count);
//   S6 a beam input reads broken: the laser is off in this tick;
//   S7 from power-up: off until a home and then a start are taken;
//   S8 from a stop (or reset) taken: off in that tick and until a later start;
//   S10 from the interlock opening: off until a start taken after it closes.
// Freestanding, no heap.
#pragma once

#include <cstdint>

#include "stemcut/controller/controller.h"
#include "stemcut/params/schema.h"
#include "stemcut/plant/plant.h"

namespace stemcut::plant {

class SafetyMonitor {
 public:
  // Closed this long (ms, at the servo's actual angle) before the laser may
  // be on: the mechanical settling the rule demands. The controller waits
  // TrapperSettleMs from its command, which covers the servo's travel at its
  // slowest rated speed plus this margin.
  static constexpr uint32_t kMinClosedBeforeLaserMs = 100;

  explicit SafetyMonitor(const params::ParamSet& in_use) : params_(in_use) {}

  // What the operator knows was taken.
  void ParamsInUse(const params::ParamSet& set) { params_ = set; }
  void TargetsLoaded(const controller::Target* targets, uint32_t count);
  void PowerUp(uint32_t now_ms);
  void HomeTaken(uint32_t now_ms);
  void StartTaken(uint32_t now_ms);
  void StopTaken(uint32_t now_ms);  // stop or reset

  // After each tick's Step(), before the plant advances: nullptr while
  // every rule holds, else the first broken rule's text.
  const char* Check(const Plant& plant, uint32_t now_ms);

  uint32_t violations() const { return violations_; }
  const char* first_violation() const { return first_; }
  uint32_t first_violation_ms() const { return first_ms_; }
  uint32_t laser_on_ticks() const { return laser_on_ticks_; }

 private:
  const char* Rule(const Plant& plant, uint32_t now_ms);
  int PoseIndex(
      const Plant& plant) const;  // the loaded target whose cut pose the gantry rests at, or -1

  params::ParamSet params_;
  controller::Target targets_[kMaxFruit] = {};
  uint32_t target_count_ = 0;
  bool homed_since_power_up_ = false;
  bool armed_ = false;  // a start was taken since the last power-up, stop, reset or e-stop
  bool interlock_was_open_ = false;
  bool closed_ = false;  // the servo was within 1° of closed in the last tick
  uint32_t closed_since_ = 0;
  int episode_pose_ = -1;       // the pose where the laser last came on
  uint32_t episode_start_ = 0;  // when it first came on there
  uint32_t violations_ = 0;
  const char* first_ = nullptr;
  uint32_t first_ms_ = 0;
  uint32_t laser_on_ticks_ = 0;
};

}  // namespace stemcut::plant
