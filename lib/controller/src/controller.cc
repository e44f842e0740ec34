#include "stemcut/controller/controller.h"

namespace stemcut::controller {

const char* ToString(Alarm alarm) {
  switch (alarm) {
#define STEMCUT_ALARM_TEXT(number, name, text) \
  case Alarm::name:                            \
    return text;
    STEMCUT_ALARMS(STEMCUT_ALARM_TEXT)
#undef STEMCUT_ALARM_TEXT
  }
  return "unknown alarm";
}

const char* ToString(State state) {
  switch (state) {
    case State::kAlarm: return "alarm";
    case State::kHoming: return "homing";
    case State::kIdle: return "idle";
    case State::kMoveBelow: return "move_below";
    case State::kRise: return "rise";
    case State::kRetract: return "retract";
    case State::kClose: return "close_trapper";
    case State::kCut: return "cut";
    case State::kOpen: return "open_trapper";
    case State::kRehome: return "rehome_lens";
  }
  return "unknown";
}

Controller::Controller(const params::ParamSet& params, const Options& options)
    : params_(params), options_(options) {}

bool Controller::InCycle() const {
  const State s = status_.state;
  return s != State::kAlarm && s != State::kHoming && s != State::kIdle;
}

bool Controller::SetParams(const params::ParamSet& params) {
  if (InCycle() || status_.state == State::kHoming) return false;
  if (params::Validate(params).status != params::Status::kOk) return false;
  // The loaded targets must stay reachable with the new approach offsets.
  for (uint32_t i = 0; i < status_.targets; ++i) {
    if (!TargetInTravel(targets_[i], params)) return false;
  }
  params_ = params;
  status_.params_fault = false;
  return true;
}

bool TargetInTravel(const Target& t, const params::ParamSet& params) {
  auto inside = [](float v, int axis) { return v >= 0.0f && v <= config::kGantryTravelMm[axis]; };  // NaN fails
  return inside(t.x_mm, 0) && inside(t.y_mm, 1) && inside(t.y_mm - config::kRetractMm, 1) &&
         inside(t.z_bottom_mm - params.approach_below_mm, 2) && inside(t.z_top_mm + params.approach_above_mm, 2) &&
         t.z_top_mm >= t.z_bottom_mm;
}

bool Controller::SetTargets(const Target* targets, uint32_t count) {
  if (InCycle() || count > config::kMaxTargets) return false;
  for (uint32_t i = 0; i < count; ++i) {
    if (!TargetInTravel(targets[i], params_)) return false;
  }
  for (uint32_t i = 0; i < count; ++i) targets_[i] = targets[i];
  status_.targets = count;
  return true;
}

void Controller::Enter(State s, uint32_t now) {
  status_.state = s;
  entered_ = now;
  if (s == State::kHoming || s == State::kRehome) StartLensHoming(now);
  if (s == State::kAlarm || s == State::kIdle) lens_homing_ = false;
  if (s == State::kMoveBelow) move_phase_ = kMoveUndecided;
  if (s == State::kClose) {
    trapper_closed_ = true;
    trapper_since_ = now;
  }
  if (s == State::kOpen) {
    trapper_closed_ = false;
    trapper_since_ = now;
  }
  if (s == State::kCut) {
    laser_on_ = true;
    laser_since_ = now;
    sweep_direction_ = 1.0f;
    sweep_since_ = now;
  }
}

void Controller::Raise(Alarm a, uint32_t now) {
  laser_on_ = false;
  status_.alarm = a;
  Enter(State::kAlarm, now);
}

void Controller::MoveTo(float x, float y, float z, Outputs* out) {
  out->gantry_move = true;
  out->gantry_target[0] = commanded_[0] = x;
  out->gantry_target[1] = commanded_[1] = y;
  out->gantry_target[2] = commanded_[2] = z;
  have_position_ = true;
}

void Controller::EmitMove(Outputs* out) {
  const State s = status_.state;
  if (s != State::kMoveBelow && s != State::kRise && s != State::kRetract) return;
  const Target& t = targets_[status_.target < config::kMaxTargets ? status_.target : 0];
  const float z_low = t.z_bottom_mm - params_.approach_below_mm;
  const float z_high = t.z_top_mm + params_.approach_above_mm;
  if (s == State::kMoveBelow) {
    // Decided once, at the start: descend first only when it is a descent.
    // The first fruit's move, the overlap, or a next approach height not
    // below the gantry go straight to the target.
    if (move_phase_ == kMoveUndecided) {
      const bool straight = !have_position_ || options_.descend_while_traversing || z_low >= commanded_[2];
      move_phase_ = straight ? kTraversing : kDescending;
    }
    if (move_phase_ == kDescending) {
      MoveTo(commanded_[0], commanded_[1], z_low, out);  // descend where the last fruit was
    } else {
      MoveTo(t.x_mm, t.y_mm, z_low, out);
    }
  } else if (s == State::kRise) {
    MoveTo(t.x_mm, t.y_mm, z_high, out);
  } else {
    MoveTo(t.x_mm, t.y_mm - config::kRetractMm, z_high, out);
  }
}

void Controller::StartLensHoming(uint32_t now) {
  lens_homing_ = true;
  homing_phase_ = 0;
  homing_since_ = now;
}

bool Controller::LensHomingTick(const Inputs& in, Outputs* out) {
  if (!lens_homing_) return true;
  const uint32_t elapsed = now_ - homing_since_;
  if (homing_phase_ == 0) {  // seek the switch
    out->lens_speed_mm_s = -config::kHomeSeekSpeedMmS;
    if (in.lens_switch) {
      homing_phase_ = 1;
      homing_since_ = now_;
    } else if (elapsed > config::kHomeSeekTimeoutMs) {
      Raise(Alarm::kHomeSwitchNotFound, now_);
    }
    return false;
  }
  out->lens_speed_mm_s = config::kHomePullOffSpeedMmS;  // pull off until it clears
  if (!in.lens_switch) {
    out->lens_speed_mm_s = 0.0f;
    lens_homing_ = false;
    return true;
  }
  if (elapsed > config::kHomePullOffTimeoutMs) Raise(Alarm::kHomePullOffFailed, now_);
  return false;
}

void Controller::NextTarget(uint32_t now) {
  if (++status_.target < status_.targets) {
    Enter(State::kMoveBelow, now);
  } else {
    Enter(State::kIdle, now);
  }
}

Outputs Controller::Tick(const Inputs& in) {
  now_ = in.now_ms;
  const uint32_t now = in.now_ms;
  Outputs out;

  // Commands first: reset and stop act in the same tick.
  switch (in.command) {
    case Command::kReset:
      laser_on_ = false;
      status_.alarm = Alarm::kNotHomed;
      Enter(State::kAlarm, now);
      break;
    case Command::kStop:
      if (InCycle() || status_.state == State::kHoming) Raise(Alarm::kStopped, now);
      break;
    case Command::kHome:
      if (in.interlock_ok && (status_.state == State::kIdle ||
                              (status_.state == State::kAlarm && status_.alarm == Alarm::kNotHomed))) {
        status_.alarm = Alarm::kNone;
        Enter(State::kHoming, now);
      }
      break;
    case Command::kStart:
      if (status_.state == State::kIdle && status_.targets > 0 && in.interlock_ok) {
        status_.target = 0;
        status_.harvested = 0;
        Enter(State::kMoveBelow, now);
      }
      break;
    case Command::kNone:
      break;
  }
  if (!in.interlock_ok && status_.state != State::kAlarm) Raise(Alarm::kInterlockOpen, now);

  const uint32_t elapsed = now - entered_;
  switch (status_.state) {
    case State::kAlarm:
    case State::kIdle:
      break;
    case State::kHoming:
      if (LensHomingTick(in, &out) && status_.state == State::kHoming) Enter(State::kIdle, now);
      break;
    case State::kRehome:
      if (LensHomingTick(in, &out) && status_.state == State::kRehome) NextTarget(now);
      break;
    case State::kMoveBelow:
    case State::kRise:
    case State::kRetract:
      // An overlapped lens homing runs alongside the move (and may raise).
      LensHomingTick(in, &out);
      if (status_.state == State::kAlarm) break;
      // in_position answers for the target sent in an earlier tick's outputs
      // (EmitMove below sends the current step's target every tick).
      if (elapsed > 0 && in.gantry_in_position) {
        if (status_.state == State::kMoveBelow && move_phase_ == kDescending) {
          move_phase_ = kTraversing;  // descended; now traverse (the move timeout restarts)
          entered_ = now;
        } else {
          Enter(status_.state == State::kMoveBelow ? State::kRise
                : status_.state == State::kRise    ? State::kRetract
                                                   : State::kClose,
                now);
        }
      } else if (elapsed > config::kMoveTimeoutMs) {
        Raise(Alarm::kMoveTimeout, now);
      }
      break;
    case State::kClose:
      if (AnyBeam(in)) {
        Raise(Alarm::kBeamBlockedBeforeCut, now);
      } else if (trapper_settled_closed()) {
        // The sweep starts from home: an overlapped lens homing must finish.
        if (LensHomingTick(in, &out) && status_.state == State::kClose) Enter(State::kCut, now);
      }
      break;
    case State::kCut: {
      const uint32_t limit_ms = static_cast<uint32_t>(params_.laser_on_time_limit_s * 1000.0f);
      if (AnyBeam(in)) {  // the fruit fell: laser off now
        status_.last_on_time_ms = now - laser_since_;
        laser_on_ = false;
        ++status_.harvested;
        Enter(State::kOpen, now);
      } else if (now - laser_since_ >= limit_ms) {
        status_.last_on_time_ms = now - laser_since_;
        Raise(Alarm::kCutTimeout, now);
      } else {
        // Sweep the lens back and forth over the stroke.
        const uint32_t leg_ms =
            static_cast<uint32_t>(1000.0f * params_.lateral_stroke_mm / params_.lateral_speed_mm_s);
        if (now - sweep_since_ >= leg_ms) {
          sweep_direction_ = -sweep_direction_;
          sweep_since_ = now;
        }
        out.lens_speed_mm_s = sweep_direction_ * params_.lateral_speed_mm_s;
      }
      break;
    }
    case State::kOpen:
      if (now - trapper_since_ >= config::kTrapperSettleMs) {
        if (options_.rehome_lens_while_moving && status_.target + 1 < status_.targets) {
          NextTarget(now);
          StartLensHoming(now);
        } else {
          Enter(State::kRehome, now);
        }
      }
      break;
  }

  EmitMove(&out);

  // The last gate, whatever the state logic above decided.
  const uint32_t limit_ms = static_cast<uint32_t>(params_.laser_on_time_limit_s * 1000.0f);
  const bool allowed = laser_on_ && status_.state == State::kCut && trapper_settled_closed() && in.interlock_ok &&
                       status_.alarm == Alarm::kNone && !AnyBeam(in) && now - laser_since_ < limit_ms;
  if (!allowed) laser_on_ = false;
  out.laser_on = allowed;
  out.trapper_deg = trapper_closed_ ? params_.trapper_closed_deg : params_.trapper_open_deg;
  if (status_.state == State::kAlarm) {
    out.lens_speed_mm_s = 0.0f;
    out.gantry_move = false;
  }
  return out;
}

}  // namespace stemcut::controller
