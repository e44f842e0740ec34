#include "stemcut/plant/plant.h"

#include <cmath>
#include <cstring>

#include "stemcut/controller/motion.h"

namespace stemcut::plant {

namespace {

constexpr float kGravityMmS2 = 9810.0f;
constexpr float kAtRestMmS = 1.0f;  // "nearly at rest" for in-position
constexpr float kTrapperToleranceDeg = 1.0f;

}  // namespace

const char* ToString(Fault fault) {
  switch (fault) {
#define STEMCUT_FAULT_CASE(enumerator, name, meaning) \
  case Fault::enumerator:                             \
    return name;
    STEMCUT_FAULTS(STEMCUT_FAULT_CASE)
#undef STEMCUT_FAULT_CASE
  }
  return "unknown";
}

bool FaultFromString(const char* name, Fault* fault) {
  for (const Fault f : kAllFaults) {
    if (std::strcmp(name, ToString(f)) == 0) {
      *fault = f;
      return true;
    }
  }
  return false;
}

void Plant::Reset(const Config& config, const Fruit* fruits, uint32_t count,
                  const FaultSpec& fault) {
  *this = Plant();
  config_ = config;
  count_ = count < kMaxFruit ? count : kMaxFruit;
  for (uint32_t i = 0; i < count_; ++i) fruits_[i] = fruits[i];
  fault_ = fault;
  for (int a = 0; a < 3; ++a) position_[a] = target_[a] = config.start_mm[a];
  lens_mm_ = config.lens_start_mm;
}

void Plant::MoveGantry(const float target_mm[3]) {
  for (int a = 0; a < 3; ++a) target_[a] = target_mm[a];
}

bool Plant::TrapperClosed() const {
  return std::fabs(servo_deg_ - config_.trapper_closed_deg) <= kTrapperToleranceDeg;
}

int Plant::StemInGroove() const {
  int nearest = -1;
  float nearest_dx = 0.0f;
  for (uint32_t i = 0; i < count_; ++i) {
    if (log_[i].cut) continue;
    const controller::Target& t = fruits_[i].target;
    const float dx = std::fabs(position_[0] - t.x_mm);
    const float dy = std::fabs(position_[1] - (t.y_mm - controller::config::kRetractMm));
    const float above = position_[2] - t.z_top_mm;
    const bool caught = dx <= config_.trapper_capture_mm && dy <= config_.depth_capture_mm &&
                        above >= config_.cut_clearance_mm && above <= config_.stem_length_mm;
    if (caught && (nearest < 0 || dx < nearest_dx)) {
      nearest = static_cast<int>(i);
      nearest_dx = dx;
    }
  }
  return nearest;
}

void Plant::Advance(float dt_s) {
  time_s_ += dt_s;
  for (int a = 0; a < 3; ++a)
    controller::StepToward(config_.axes[a], target_[a], dt_s, &position_[a], &velocity_[a]);
  lens_mm_ += static_cast<float>(lens_rate_) / controller::config::kLensStepsPerMm * dt_s;
  if (lens_mm_ < config_.lens_min_mm) lens_mm_ = config_.lens_min_mm;
  if (lens_mm_ > config_.lens_max_mm) lens_mm_ = config_.lens_max_mm;
  const float servo_step = config_.servo_speed_deg_s * dt_s;
  const float servo_error = servo_target_ - servo_deg_;
  servo_deg_ += std::fabs(servo_error) <= servo_step
                    ? servo_error
                    : (servo_error > 0.0f ? servo_step : -servo_step);

  // The stem under the laser.
  const int stem = StemInGroove();
  if (laser_) {
    if (stem >= 0 && TrapperClosed() && lens_rate_ != 0) {
      FruitLog& log = log_[stem];
      if (cut_started_s_ < 0.0f) cut_started_s_ = time_s_;
      log.exposure_s += dt_s;
      const bool never =
          fault_.fault == Fault::kStemNeverCuts && static_cast<uint32_t>(stem) == fault_.fruit;
      if (!never && log.exposure_s >= fruits_[stem].cut_time_s) {
        log.cut = true;
        log.parted_at_s = time_s_;
        falling_ = stem;
        fall_s_ = 0.0f;
      }
    } else if (stem < 0 && falling_ < 0) {
      stray_laser_s_ += dt_s;
    }
  } else {
    cut_started_s_ = -1.0f;
  }

  if (laser_ && (estop_open_ || !operator_interlock_ok_)) laser_after_estop_s_ += dt_s;
  // The e-stop, once pressed, stays open.
  if (fault_.fault == Fault::kEstopMidCut && cut_started_s_ >= 0.0f && stem >= 0 &&
      static_cast<uint32_t>(stem) == fault_.fruit && time_s_ - cut_started_s_ >= fault_.after_s) {
    estop_open_ = true;
  }

  // The falling fruit crosses the beams between its leading and trailing edge.
  beam_broken_ = glitch_us_ > 0;
  const uint32_t dt_us = static_cast<uint32_t>(dt_s * 1e6f + 0.5f);
  glitch_us_ = glitch_us_ > dt_us ? glitch_us_ - dt_us : 0;
  if (falling_ >= 0) {
    fall_s_ += dt_s;
    const float h = config_.fall_height_mm;
    const float t_in = std::sqrt(2.0f * h / kGravityMmS2);
    const float t_out = std::sqrt(2.0f * (h + config_.fruit_length_mm) / kGravityMmS2);
    if (fall_s_ >= t_in && fall_s_ <= t_out) {
      beam_broken_ = beam_broken_ || !(fault_.fault == Fault::kBeamNeverBreaks &&
                                       static_cast<uint32_t>(falling_) == fault_.fruit);
      log_[falling_].detected = log_[falling_].detected || beam_broken_;
    }
    if (fall_s_ > t_out) falling_ = -1;
  }
}

bool Plant::ReadPin(controller::Pin pin) const {
  using controller::Pin;
  switch (pin) {
    case Pin::kInterlockOk:
      return !estop_open_ && operator_interlock_ok_;
    case Pin::kBeam0Broken:
      if (fault_.fault == Fault::kBeamStuck) {
        // Stuck from the fruit's cycle on: once the earlier fruit are all cut.
        bool earlier_cut = true;
        for (uint32_t i = 0; i < fault_.fruit && i < count_; ++i)
          earlier_cut = earlier_cut && log_[i].cut;
        if (earlier_cut && falling_ < 0) return true;
      }
      return beam_broken_;
    case Pin::kBeam1Broken:
    case Pin::kBeam2Broken:
      return beam_broken_;
    case Pin::kLensSwitch:
      if (fault_.fault == Fault::kLensSwitchDead) return false;
      if (fault_.fault == Fault::kLensSwitchStuck) return true;
      return lens_mm_ <= 0.0f;
    case Pin::kGantryInPosition: {
      bool in = true;
      for (int a = 0; a < 3; ++a) {
        in = in && std::fabs(position_[a] - target_[a]) <= config_.in_position_tolerance_mm &&
             std::fabs(velocity_[a]) < kAtRestMmS;
      }
      return in;
    }
  }
  return false;
}

}  // namespace stemcut::plant
