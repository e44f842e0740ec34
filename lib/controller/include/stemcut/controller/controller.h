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
// Commands (home, start, stop, reset) act in the tick they arrive in,
// through Apply(), which says at once whether each was taken or why not:
// nothing acknowledged is silently dropped or replaced (the link answers
// with Apply's code). A stop always is taken, and once taken it takes
// precedence for the rest of its tick (Machine refuses any later command of
// that tick with kStopTakesPrecedence).
//
// Beams are debounced on the way into the state machine: a break counts as
// the fruit falling (or, before the cut, as a blocked beam) once it has read
// broken for beam_debounce_ms. The laser does not wait for that: a beam
// broken in this tick turns it off in this tick (S6); a break that clears
// before it is confirmed was a glitch, and the cut goes on.
//
// Laser safety, as rules. The tests check them against what the plant sees
// (the laser pin, the servo's angle, the interlock and beam inputs, the
// gantry's pose, the flash bytes and the log of acknowledged commands),
// never through this class's accessors:
//   S1 the laser is on only in kCut: the gantry at rest at a loaded target's
//      cut pose;
//   S2 ... with the trapper closed and settled (TrapperSettleMs: its travel
//      at the servo's slowest rated speed, plus a margin);
//   S3 ... with the interlock healthy in this tick's inputs;
//   S4 ... with the on-time below the parameter set's limit;
//   S5 ... and never while an alarm is active;
//   S6 a broken beam in this tick's inputs turns it off in this tick;
//   S7 power-up comes up with the laser off, in kAlarm(kNotHomed) until homed;
//   S8 an acknowledged stop turns the laser off within the tick it is
//      acknowledged in, and it stays off until a start acknowledged later;
//   S9 a refused parameter write changes nothing: the flash bytes and the
//      set in use are what they were (every check runs before the store);
//   S10 every fault ends in kAlarm with the laser off; only reset leaves it,
//      back to kNotHomed.
// Firmware cannot keep a floating laser-enable pin low during power-up,
// before it runs: the board needs a pull-down on that line and a hardware
// interlock in series with it.
#pragma once

#include <cstdint>

#include "stemcut/controller/alarms.h"
#include "stemcut/controller/config.h"
#include "stemcut/controller/replies.h"
#include "stemcut/params/schema.h"

namespace stemcut::controller {

// The states, with the numbers the status reply carries: a number never
// changes meaning; new states are added at the end.
#define STEMCUT_STATES(X)        \
  X(0, kAlarm, "alarm")          \
  X(1, kHoming, "homing")        \
  X(2, kIdle, "idle")            \
  X(3, kMoveBelow, "move_below") \
  X(4, kRise, "rise")            \
  X(5, kRetract, "retract")      \
  X(6, kClose, "close_trapper")  \
  X(7, kCut, "cut")              \
  X(8, kOpen, "open_trapper")    \
  X(9, kRehome, "rehome_lens")

enum class State : uint8_t {
#define STEMCUT_STATE_ENUM(number, name, text) name = number,
  STEMCUT_STATES(STEMCUT_STATE_ENUM)
#undef STEMCUT_STATE_ENUM
};
// The state's name; "unknown" for numbers not in the table.
const char* ToString(State state);

struct Target {
  float x_mm = 0.0f, y_mm = 0.0f;
  float z_bottom_mm = 0.0f, z_top_mm = 0.0f;  // the fruit's lower bound and top
};

// How long the trapper is given to move between its open and closed angles
// and settle, ms (config.h: kTrapperMinSpeedDegS, kTrapperSettleMarginMs).
uint32_t TrapperSettleMs(const params::ParamSet& params);

// True when every pose of a cycle at `t` (below, above, retracted) lies
// inside the gantry's travel (config::kGantryTravelMm) and t is finite.
bool TargetInTravel(const Target& t, const params::ParamSet& params);

// What the link's home, start, stop and reset messages and the front
// panel's buttons ask for.
enum class Command : uint8_t { kNone = 0, kHome = 1, kStart = 2, kStop = 3, kReset = 4 };
const char* ToString(Command command);

struct Inputs {
  uint32_t now_ms = 0;
  bool interlock_ok = false;  // e-stop chain and door closed
  bool beam_broken[3] = {};   // photo-interrupters under the groove (dead emitter reads broken)
  bool lens_switch = false;   // lens stage at its limit switch
  bool gantry_in_position = false;
  Command command = Command::kNone;  // applied first, as Apply() would (tests drive it this way)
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
  uint32_t target = 0;  // index of the target in progress
  uint32_t targets = 0;
  uint32_t harvested = 0;
  uint32_t last_on_time_ms = 0;  // the last cut's time from laser on to its end, whatever ended it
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

  // Acts on a command now (its effect shows in this tick's outputs) and says
  // whether it was taken: kOk, or why not (kNotNow, kNoTargets,
  // kInterlockOpen). Stop and reset are always taken.
  Reply Apply(Command command, uint32_t now_ms, bool interlock_ok);

  // Whether `params` would be taken now: kOk, kBusy (during a cycle or
  // homing), kParamsRejected (it does not validate; *why says how), or
  // kTargetOutOfTravel (a loaded target would leave the travel with its
  // approach offsets). Changes nothing.
  Reply CheckParams(const params::ParamSet& params, params::Result* why = nullptr) const;
  // Takes `params` if CheckParams says kOk (clearing params_fault).
  Reply SetParams(const params::ParamSet& params);
  // At boot: the compiled-in defaults are in use (no valid set in flash).
  void MarkParamsFault() { status_.params_fault = true; }

  // Targets, loaded in chunks: the list has `total` targets, this chunk
  // holds [index, index + count). index 0 begins a new list (the previous
  // one is dropped once the chunk is taken); later chunks must continue it.
  // The list is in use (start allowed) once every target is in. Refused,
  // changing nothing: during a cycle (kBusy), total beyond kMaxTargets
  // (kTooManyTargets), a chunk past total (kBadLength), out of order
  // (kTargetsOutOfOrder), a target outside the travel (kTargetOutOfTravel).
  Reply LoadTargets(uint32_t total, uint32_t index, const Target* targets, uint32_t count);
  // A whole list in one chunk.
  bool SetTargets(const Target* targets, uint32_t count) {
    return LoadTargets(count, 0, targets, count) == Reply::kOk;
  }

  // One control tick: outputs from this tick's inputs.
  Outputs Tick(const Inputs& in);

  const Status& status() const { return status_; }
  bool trapper_settled_closed() const {
    return trapper_closed_ && now_ - trapper_since_ >= trapper_settle_ms_;
  }
  uint32_t laser_on_ms(uint32_t now) const { return laser_on_ ? now - laser_since_ : 0; }
  const params::ParamSet& params() const { return params_; }

 private:
  void Enter(State s, uint32_t now);
  void Raise(Alarm a, uint32_t now);
  bool InCycle() const;
  static bool AnyBeam(const Inputs& in) {
    return in.beam_broken[0] || in.beam_broken[1] || in.beam_broken[2];
  }
  // The beams after the debounce: broken for beam_debounce_ms up to now.
  bool BeamConfirmed(const Inputs& in);
  void MoveTo(float x, float y, float z, Outputs* out);
  void EmitMove(Outputs* out);  // the gantry target of the current move step
  void StartLensHoming(uint32_t now);
  // One tick of lens homing: true once done; raises its alarm on failure.
  bool LensHomingTick(const Inputs& in, Outputs* out);
  void NextTarget(uint32_t now);

  params::ParamSet params_;
  uint32_t on_time_limit_ms_ = 0;   // params_.laser_on_time_limit_s in ms
  uint32_t trapper_settle_ms_ = 0;  // TrapperSettleMs(params_)
  Options options_;
  Target targets_[config::kMaxTargets] = {};
  Status status_;
  uint32_t now_ = 0;
  uint32_t entered_ = 0;       // when the current state was entered
  bool lens_homing_ = false;   // a lens homing is in progress
  uint8_t homing_phase_ = 0;   // 0 seek, 1 pull-off
  uint32_t homing_since_ = 0;  // start of the current homing phase
  // kMoveBelow's two legs: undecided at entry, then descending (at the
  // previous x, y) and traversing, or traversing straight away.
  static constexpr uint8_t kMoveUndecided = 0, kDescending = 1, kTraversing = 2;
  uint8_t move_phase_ = kMoveUndecided;
  bool have_position_ = false;  // a gantry target was commanded before
  float commanded_[3] = {};     // the last gantry target commanded
  bool trapper_closed_ = false;
  uint32_t trapper_since_ = 0;
  bool laser_on_ = false;
  uint32_t laser_since_ = 0;
  float sweep_direction_ = 1.0f;
  uint32_t sweep_since_ = 0;
  bool beam_raw_ = false;       // a beam read broken in the last tick
  uint32_t beam_since_ = 0;     // since when it has read broken
  uint32_t loading_total_ = 0;  // a list being loaded: its size ...
  uint32_t loaded_ = 0;         // ... and how many are in
};

}  // namespace stemcut::controller
