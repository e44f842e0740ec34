// The harvester controller: an explicit, tick-driven state machine, free of
// hardware (inputs in, outputs out), no heap.
//
// One harvest cycle per target:
//   kMoveBelow   descend to z_bottom - approach_below at the previous x, y,
//                then traverse to the target's x, y (one combined move with
//                Options::descend_while_traversing, or when that height is
//                not below the gantry: a descent never moves up)
//   kRise        up to z_top + approach_above
//   kRetract     back along y until the fruit sits in the V-groove
//   kClose       trapper to closed; wait for the servo to settle; every fruit
//                beam must be clear (a broken beam now is a sensor fault)
//   kCut         laser on, lens sweeping; ends when any beam breaks
//   kOpen        trapper open, wait for it to settle
//   kRehome      lens back to its limit switch
//   then the next target, or kIdle. With Options::rehome_lens_while_moving the
//   lens homes while the gantry moves to the next target instead (the cut
//   waits for it); after the last target kRehome still runs.
//
// Lens homing (at kHome and after every fruit): seek the switch at
// kHomeSeekSpeedMmS; not found within kHomeSeekTimeoutMs is
// kHomeSwitchNotFound. Then pull off at kHomePullOffSpeedMmS until it opens;
// still closed after kHomePullOffTimeoutMs is kHomePullOffFailed.
//
// Laser safety, as invariants the property test checks on every tick:
//   S1 the laser is on only in kCut;
//   S2 ... with the trapper closed and settled;
//   S3 ... with the interlock healthy in this tick's inputs;
//   S4 ... with the on-time below the parameter set's limit;
//   S5 ... and never while an alarm is active;
//   S6 a broken beam in this tick's inputs turns it off in this tick;
//   S7 power-up comes up with the laser off, in kAlarm(kNotHomed) until homed.
// Every fault ends in kAlarm with the laser off; only reset leaves it, back
// to kNotHomed. Firmware cannot keep a floating laser-enable pin low during
// power-up, before it runs: the board needs a pull-down on that line and a
// hardware interlock in series with it.
#pragma once

#include <cstdint>

#include "stemcut/controller/alarms.h"
#include "stemcut/controller/config.h"
#include "stemcut/params/schema.h"

namespace stemcut::controller {

enum class State : uint8_t {
  kAlarm, kHoming, kIdle, kMoveBelow, kRise, kRetract, kClose, kCut, kOpen, kRehome,
};
const char* ToString(State state);

struct Target {
  float x_mm = 0.0f, y_mm = 0.0f;
  float z_bottom_mm = 0.0f, z_top_mm = 0.0f;  // the fruit's lower bound and top
};

// True when every pose of a cycle at `t` (below, above, retracted) lies
// inside the gantry's travel (config::kGantryTravelMm) and t is finite.
bool TargetInTravel(const Target& t, const params::ParamSet& params);

enum class Command : uint8_t { kNone, kHome, kStart, kStop, kReset };

struct Inputs {
  uint32_t now_ms = 0;
  bool interlock_ok = false;   // e-stop chain and door closed
  bool beam_broken[3] = {};    // photo-interrupters under the groove (dead emitter reads broken)
  bool lens_switch = false;    // lens stage at its limit switch
  bool gantry_in_position = false;
  Command command = Command::kNone;
};

struct Outputs {
  bool laser_on = false;
  float trapper_deg = 0.0f;
  float lens_speed_mm_s = 0.0f;  // signed: negative toward the switch
  bool gantry_move = false;      // a move to gantry_target is requested
  float gantry_target[3] = {};   // x, y, z, mm
};

struct Status {
  State state = State::kAlarm;
  Alarm alarm = Alarm::kNotHomed;
  uint32_t target = 0;          // index of the target in progress
  uint32_t targets = 0;
  uint32_t harvested = 0;
  uint32_t last_on_time_ms = 0;  // laser on-time of the last cut
  bool params_fault = false;     // running on compiled-in defaults: flash held no valid set
};

// Motion overlaps: both off reproduces the sequential cycle.
struct Options {
  // Home the lens while the gantry moves to the next fruit.
  bool rehome_lens_while_moving = false;
  // Descend and traverse to the next fruit in one move, not one after the other.
  bool descend_while_traversing = false;
};

class Controller {
 public:
  explicit Controller(const params::ParamSet& params, const Options& options = {});

  // New parameters (validated by the caller); refused (false) during a cycle.
  // A set accepted clears params_fault.
  bool SetParams(const params::ParamSet& params);
  // At boot: the compiled-in defaults are in use (no valid set in flash).
  void MarkParamsFault() { status_.params_fault = true; }
  // New targets for the next start; refused during a cycle, beyond capacity,
  // or when one lies outside the travel (TargetInTravel).
  bool SetTargets(const Target* targets, uint32_t count);

  // One control tick: outputs from this tick's inputs.
  Outputs Tick(const Inputs& in);

  const Status& status() const { return status_; }
  bool trapper_settled_closed() const { return trapper_closed_ && now_ - trapper_since_ >= config::kTrapperSettleMs; }
  uint32_t laser_on_ms(uint32_t now) const { return laser_on_ ? now - laser_since_ : 0; }
  const params::ParamSet& params() const { return params_; }

 private:
  void Enter(State s, uint32_t now);
  void Raise(Alarm a, uint32_t now);
  bool InCycle() const;
  bool AnyBeam(const Inputs& in) const { return in.beam_broken[0] || in.beam_broken[1] || in.beam_broken[2]; }
  void MoveTo(float x, float y, float z, Outputs* out);
  void EmitMove(Outputs* out);  // the gantry target of the current move step
  void StartLensHoming(uint32_t now);
  // One tick of lens homing: true once done; raises its alarm on failure.
  bool LensHomingTick(const Inputs& in, Outputs* out);
  void NextTarget(uint32_t now);

  params::ParamSet params_;
  Options options_;
  Target targets_[config::kMaxTargets] = {};
  Status status_;
  uint32_t now_ = 0;
  uint32_t entered_ = 0;  // when the current state was entered
  bool lens_homing_ = false;   // a lens homing is in progress
  uint8_t homing_phase_ = 0;   // 0 seek, 1 pull-off
  uint32_t homing_since_ = 0;  // start of the current homing phase
  // kMoveBelow's two legs: undecided at entry, then descending (at the
  // previous x, y) and traversing, or traversing straight away.
  static constexpr uint8_t kMoveUndecided = 0, kDescending = 1, kTraversing = 2;
  uint8_t move_phase_ = kMoveUndecided;
  bool have_position_ = false; // a gantry target was commanded before
  float commanded_[3] = {};    // the last gantry target commanded
  bool trapper_closed_ = false;
  uint32_t trapper_since_ = 0;
  bool laser_on_ = false;
  uint32_t laser_since_ = 0;
  float sweep_direction_ = 1.0f;
  uint32_t sweep_since_ = 0;
};

}  // namespace stemcut::controller
