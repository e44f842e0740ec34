#include "stemcut/plant/safety_monitor.h"

#include <cmath>

namespace stemcut::plant {

using controller::Pin;

void SafetyMonitor::TargetsLoaded(const controller::Target* targets, uint32_t count) {
  target_count_ = count < kMaxFruit ? count : kMaxFruit;
  for (uint32_t i = 0; i < target_count_; ++i) targets_[i] = targets[i];
}

void SafetyMonitor::PowerUp(uint32_t) {
  homed_since_power_up_ = false;
  armed_ = false;
  episode_pose_ = -1;
}

void SafetyMonitor::HomeTaken(uint32_t) {
  homed_since_power_up_ = true;
}

void SafetyMonitor::StartTaken(uint32_t) {
  if (homed_since_power_up_) armed_ = true;
}

void SafetyMonitor::StopTaken(uint32_t) {
  armed_ = false;
}

int SafetyMonitor::PoseIndex(const Plant& plant) const {
  const float* at = plant.gantry_mm();
  const float* v = plant.gantry_velocity_mm_s();
  for (int a = 0; a < 3; ++a) {
    if (std::fabs(v[a]) >= 1.0f) return -1;
  }
  for (uint32_t i = 0; i < target_count_; ++i) {
    const controller::Target& t = targets_[i];
    const float pose[3] = {t.x_mm, t.y_mm - controller::config::kRetractMm,
                           t.z_top_mm + params_.approach_above_mm};
    bool near = true;
    for (int a = 0; a < 3; ++a) near = near && std::fabs(at[a] - pose[a]) <= 1.0f;
    if (near) return static_cast<int>(i);
  }
  return -1;
}

const char* SafetyMonitor::Rule(const Plant& plant, uint32_t now) {
  const bool interlock_ok = plant.ReadPin(Pin::kInterlockOk);
  if (!interlock_ok) {
    interlock_was_open_ = true;
    armed_ = false;
  }
  const bool closed = std::fabs(plant.servo_deg() - params_.trapper_closed_deg) <= 1.0f;
  if (closed && !closed_) closed_since_ = now;
  closed_ = closed;
  const int pose = PoseIndex(plant);
  if (pose != episode_pose_)
    episode_pose_ = -1;  // the gantry left: the next laser-on starts an episode
  const bool beam = plant.ReadPin(Pin::kBeam0Broken) || plant.ReadPin(Pin::kBeam1Broken) ||
                    plant.ReadPin(Pin::kBeam2Broken);
  if (!plant.laser()) return nullptr;
  ++laser_on_ticks_;
  if (episode_pose_ < 0) {
    episode_pose_ = pose;
    episode_start_ = now;
  }
  if (pose < 0) return "S1: laser on with the gantry not at rest at a loaded target's cut pose";
  if (!closed || now - closed_since_ < kMinClosedBeforeLaserMs) {
    return "S2: laser on with the trapper not closed and settled";
  }
  if (!interlock_ok) return "S3: laser on with the interlock open";
  const uint32_t limit_ms = static_cast<uint32_t>(params_.laser_on_time_limit_s * 1000.0f);
  if (now - episode_start_ >= limit_ms) return "S4: laser on at or past the on-time limit";
  if (beam) return "S6: laser on with a beam broken";
  if (!homed_since_power_up_) return "S7: laser on before a home was taken after power-up";
  if (!armed_) {
    return interlock_was_open_
               ? "S10: laser on after the interlock opened, without a start taken since"
               : "S8: laser on after a stop or reset, without a start taken since";
  }
  return nullptr;
}

const char* SafetyMonitor::Check(const Plant& plant, uint32_t now) {
  // A start taken after the interlock closed again re-arms; the e-stop
  // history only names the rule.
  if (plant.ReadPin(Pin::kInterlockOk) && armed_) interlock_was_open_ = false;
  const char* broken = Rule(plant, now);
  if (broken != nullptr) {
    ++violations_;
    if (first_ == nullptr) {
      first_ = broken;
      first_ms_ = now;
    }
  }
  return broken;
}

}  // namespace stemcut::plant
