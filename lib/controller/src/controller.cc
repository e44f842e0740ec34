#include "stemcut/controller/controller.h"

#include "stemcut/params/code_table.h"

namespace stemcut::controller {

const char* ToString(Alarm alarm) {
  static constexpr CodeText kTexts[] = {STEMCUT_ALARMS(STEMCUT_CODE_TEXT)};
  return LookUpCode(kTexts, static_cast<uint8_t>(alarm), "unknown alarm");
}

const char* ToString(Reply reply) {
  static constexpr CodeText kTexts[] = {STEMCUT_REPLIES(STEMCUT_CODE_TEXT)};
  return LookUpCode(kTexts, static_cast<uint8_t>(reply), "unknown reply");
}

const char* ToString(State state) {
  static constexpr CodeText kTexts[] = {STEMCUT_STATES(STEMCUT_CODE_TEXT)};
  return LookUpCode(kTexts, static_cast<uint8_t>(state), "unknown");
}

const char* ToString(Command command) {
  switch (command) {
    case Command::kNone:
      return "none";
    case Command::kHome:
      return "home";
    case Command::kStart:
      return "start";
    case Command::kStop:
      return "stop";
    case Command::kReset:
      return "reset";
  }
  return "unknown";
}

namespace {

uint32_t OnTimeLimitMs(const params::ParamSet& p) {
  return static_cast<uint32_t>(p.laser_on_time_limit_s * 1000.0f);
}

}  // namespace

uint32_t TrapperSettleMs(const params::ParamSet& p) {
  float travel = p.trapper_closed_deg - p.trapper_open_deg;
  if (travel < 0.0f) travel = -travel;
  if (!(travel <= 360.0f)) travel = 360.0f;  // NaN or beyond the servo: the longest wait
  const uint32_t ms =
      static_cast<uint32_t>(1000.0f * travel / config::kTrapperMinSpeedDegS + 0.999f) +
      config::kTrapperSettleMarginMs;
  return ms > config::kTrapperSettleMs ? ms : config::kTrapperSettleMs;
}

Controller::Controller(const params::ParamSet& params, const Options& options)
    : params_(params),
      on_time_limit_ms_(OnTimeLimitMs(params)),
      trapper_settle_ms_(TrapperSettleMs(params)),
      options_(options) {}

bool Controller::InCycle() const {
  const State s = status_.state;
  return s != State::kAlarm && s != State::kHoming && s != State::kIdle;
}

Reply Controller::CheckParams(const params::ParamSet& params, params::Result* why) const {
  const params::Result valid = params::Validate(params);
  if (why) *why = valid;
  if (!valid.ok()) return Reply::kParamsRejected;
  if (InCycle() || status_.state == State::kHoming) return Reply::kBusy;
  // The loaded targets (and those of a list being loaded) must stay
  // reachable with the new approach offsets.
  const uint32_t held = status_.targets > loaded_ ? status_.targets : loaded_;
  for (uint32_t i = 0; i < held; ++i) {
    if (!TargetInTravel(targets_[i], params)) return Reply::kTargetOutOfTravel;
  }
  return Reply::kOk;
}

Reply Controller::SetParams(const params::ParamSet& params) {
  const Reply r = CheckParams(params);
  if (r != Reply::kOk) return r;
  params_ = params;
  on_time_limit_ms_ = OnTimeLimitMs(params);
  trapper_settle_ms_ = TrapperSettleMs(params);
  status_.params_fault = false;
  return Reply::kOk;
}

bool TargetInTravel(const Target& t, const params::ParamSet& params) {
  auto inside = [](float v, int axis) {
    return v >= 0.0f && v <= config::kGantryTravelMm[axis];
  };  // NaN fails
  return inside(t.x_mm, 0) && inside(t.y_mm, 1) && inside(t.y_mm - config::kRetractMm, 1) &&
         inside(t.z_bottom_mm - params.approach_below_mm, 2) &&
         inside(t.z_top_mm + params.approach_above_mm, 2) && t.z_top_mm >= t.z_bottom_mm;
}

Reply Controller::LoadTargets(uint32_t total, uint32_t index, const Target* targets,
                              uint32_t count) {
  if (InCycle()) return Reply::kBusy;
  if (total > config::kMaxTargets) return Reply::kTooManyTargets;
  if (index > total || count > total - index) return Reply::kBadLength;
  if (index != 0 && (loading_total_ != total || index != loaded_)) return Reply::kTargetsOutOfOrder;
  for (uint32_t i = 0; i < count; ++i) {
    if (!TargetInTravel(targets[i], params_)) return Reply::kTargetOutOfTravel;
  }
  if (index == 0) {  // a new list replaces the one in use
    status_.targets = 0;
    loading_total_ = total;
    loaded_ = 0;
  }
  for (uint32_t i = 0; i < count; ++i) targets_[index + i] = targets[i];
  loaded_ = index + count;
  if (loaded_ == total) {
    status_.targets = total;
    loading_total_ = 0;
  }
  return Reply::kOk;
}

Reply Controller::Apply(Command command, uint32_t now, bool interlock_ok) {
  now_ = now;
  switch (command) {
    case Command::kNone:
      return Reply::kOk;
    case Command::kReset:
      laser_on_ = false;
      status_.alarm = Alarm::kNotHomed;
      Enter(State::kAlarm, now);
      return Reply::kOk;
    case Command::kStop:
      if (InCycle() || status_.state == State::kHoming) Raise(Alarm::kStopped, now);
      laser_on_ = false;
      return Reply::kOk;
    case Command::kHome:
      if (!(status_.state == State::kIdle ||
            (status_.state == State::kAlarm && status_.alarm == Alarm::kNotHomed))) {
        return Reply::kNotNow;
      }
      if (!interlock_ok) return Reply::kInterlockOpen;
      status_.alarm = Alarm::kNone;
      Enter(State::kHoming, now);
      return Reply::kOk;
    case Command::kStart:
      if (status_.state != State::kIdle) return Reply::kNotNow;
      if (status_.targets == 0) return Reply::kNoTargets;
      if (!interlock_ok) return Reply::kInterlockOpen;
      status_.target = 0;
      status_.harvested = 0;
      Enter(State::kMoveBelow, now);
      return Reply::kOk;
  }
  return Reply::kUnknownCommand;
}

void Controller::Enter(State s, uint32_t now) {
  if (status_.state == State::kCut && s != State::kCut)
    status_.last_on_time_ms = now - laser_since_;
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
      const bool straight =
          !have_position_ || options_.descend_while_traversing || z_low >= commanded_[2];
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

bool Controller::BeamConfirmed(const Inputs& in) {
  const bool raw = AnyBeam(in);
  if (raw && !beam_raw_) beam_since_ = in.now_ms;
  beam_raw_ = raw;
  return raw && in.now_ms - beam_since_ + config::kTickMs >= params_.beam_debounce_ms;
}

Outputs Controller::Tick(const Inputs& in) {
  now_ = in.now_ms;
  const uint32_t now = in.now_ms;
  Outputs out;

  if (in.command != Command::kNone) Apply(in.command, now, in.interlock_ok);
  if (!in.interlock_ok && status_.state != State::kAlarm) Raise(Alarm::kInterlockOpen, now);
  const bool beam_confirmed = BeamConfirmed(in);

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
      if (beam_confirmed) {
        Raise(Alarm::kBeamBlockedBeforeCut, now);
      } else if (trapper_settled_closed() && !AnyBeam(in)) {
        // The sweep starts from home: an overlapped lens homing must finish.
        if (LensHomingTick(in, &out) && status_.state == State::kClose) Enter(State::kCut, now);
      }
      break;
    case State::kCut: {
      if (beam_confirmed) {  // the fruit fell (the laser went off at the first broken tick)
        laser_on_ = false;
        ++status_.harvested;
        Enter(State::kOpen, now);
      } else if (now - laser_since_ >= on_time_limit_ms_) {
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
      if (now - trapper_since_ >= trapper_settle_ms_) {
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

  // The last gate, whatever the state logic above decided. A broken beam
  // holds the laser off without ending the cut (it may be a glitch, see
  // the debounce); anything else that fails here ends it.
  const bool may_fire = laser_on_ && status_.state == State::kCut && trapper_settled_closed() &&
                        in.interlock_ok && status_.alarm == Alarm::kNone &&
                        now - laser_since_ < on_time_limit_ms_;
  if (!may_fire) laser_on_ = false;
  out.laser_on = may_fire && !AnyBeam(in);
  out.trapper_deg = trapper_closed_ ? params_.trapper_closed_deg : params_.trapper_open_deg;
  if (status_.state == State::kAlarm) {
    out.lens_speed_mm_s = 0.0f;
    out.gantry_move = false;
  }
  return out;
}

}  // namespace stemcut::controller
