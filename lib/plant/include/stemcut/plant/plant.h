// A plant model of the harvester for the controller to drive, in place of
// the machine: the gantry, the lens stage and its switch, the trapper servo,
// the laser, the stem in the groove and the fruit falling through the beams.
//
//   Gantry     three independent axes, each following its target with a
//              speed and an acceleration limit (controller/motion.h, the
//              profile the board build steps the drives with). In position:
//              every axis within tolerance and nearly at rest.
//   Lens       position integrates the step rate (steps/mm from config.h),
//              between hard stops; the switch is closed at position ≤ 0.
//   Servo      slews to its commanded angle at a fixed rate.
//   Stem       fruit k's stem hangs straight up from the top of the fruit
//              (x, y, z_top) for stem_length_mm. It is in the groove when
//              the groove stands on that stem where the trapper can catch
//              it: across the row within trapper_capture_mm of it (the
//              V-shaped trapper and groove funnel it into the notch), along
//              the approach within depth_capture_mm of y − retract (the
//              fruit pressed against the groove), and in height between
//              cut_clearance_mm above the fruit's top (clear of the calyx)
//              and the stem's end. Of several such stems, the nearest
//              across the row. Where the controller sent the gantry does
//              not enter: a target that is a few mm off still catches the
//              stem, one that misses leaves the groove empty. It takes
//              laser exposure while the laser is on, the trapper
//              is closed and the lens sweeps; it parts once the exposure
//              reaches the fruit's cut time.
//   Fall       the fruit drops from rest: it reaches the beams after
//              √(2h/g) and breaks them while its length passes.
//
// Faults can be injected (FaultSpec). Freestanding, no heap.
#pragma once

#include <cstdint>

#include "stemcut/controller/config.h"
#include "stemcut/controller/controller.h"
#include "stemcut/controller/hal.h"
#include "stemcut/controller/motion.h"

namespace stemcut::plant {

using controller::AxisLimits;  // stemcut/controller/motion.h

struct Config {
  AxisLimits axes[3];                      // x, y, z
  float start_mm[3] = {0.0f, 0.0f, 0.0f};  // gantry position at power-up
  float in_position_tolerance_mm = 0.05f;
  float lens_start_mm = 2.0f;        // lens stage at power-up, mm from the switch
  float lens_min_mm = -0.5f;         // hard stop behind the switch
  float lens_max_mm = 5.5f;          // hard stop at the end of the stroke
  float servo_speed_deg_s = 600.0f;  // a mini servo: 60° in 0.1 s
  float fall_height_mm = 60.0f;      // groove to the beams
  float fruit_length_mm = 30.0f;     // along the fall
  // Where the groove catches a stem (see Stem above). The groove is 25 mm
  // wide with a 4 mm notch; the trapper's V is 28 mm wide.
  float trapper_capture_mm = 12.5f;   // across the row (x), either side: half the groove's width
  float depth_capture_mm = 3.0f;      // along the approach (y), either side of y − retract
  float cut_clearance_mm = 5.0f;      // lowest groove height above the fruit's top (the calyx)
  float stem_length_mm = 60.0f;       // the stem above the fruit's top: highest groove height
  float trapper_closed_deg = 120.0f;  // the parameter set's: the stem is trapped at this angle
};

struct Fruit {
  controller::Target target;  // where it hangs
  float cut_time_s = 3.0f;    // laser exposure its stem needs
};

// The faults the plant can inject, one table: (enumerator, name as
// `stemcut sim --fault` takes it, what happens). Help texts, the sim's
// fault tests and ToString come from it.
#define STEMCUT_FAULTS(X)                                                              \
  X(kNone, "none", "no fault")                                                         \
  X(kBeamNeverBreaks, "beam_never_breaks",                                             \
    "the beams miss the fruit as it falls (all three dead)")                           \
  X(kBeamStuck, "beam_stuck", "beam 0 reads broken from the fruit's cycle on")         \
  X(kLensSwitchDead, "lens_switch_dead", "the lens switch never closes")               \
  X(kLensSwitchStuck, "lens_switch_stuck", "the lens switch never opens")              \
  X(kEstopMidCut, "estop_mid_cut", "the interlock opens after_s into the fruit's cut") \
  X(kStemNeverCuts, "stem_never_cuts", "the fruit's stem does not part (too thick, missed)")

enum class Fault : uint8_t {
#define STEMCUT_FAULT_ENUM(enumerator, name, meaning) enumerator,
  STEMCUT_FAULTS(STEMCUT_FAULT_ENUM)
#undef STEMCUT_FAULT_ENUM
};
inline constexpr Fault kAllFaults[] = {
#define STEMCUT_FAULT_ROW(enumerator, name, meaning) Fault::enumerator,
    STEMCUT_FAULTS(STEMCUT_FAULT_ROW)
#undef STEMCUT_FAULT_ROW
};
const char* ToString(Fault fault);
// Parses a name as ToString prints it; false if unknown.
bool FaultFromString(const char* name, Fault* fault);

struct FaultSpec {
  Fault fault = Fault::kNone;
  uint32_t fruit = 0;    // the fruit (index) it hits
  float after_s = 0.5f;  // kEstopMidCut: seconds into the cut
};

inline constexpr uint32_t kMaxFruit = controller::config::kMaxTargets;

// What happened to one fruit, as the plant saw it.
struct FruitLog {
  bool cut = false;          // its stem parted
  bool detected = false;     // it broke a beam while falling
  float exposure_s = 0.0f;   // laser exposure its stem received
  float parted_at_s = 0.0f;  // plant time its stem parted
};

class Plant {
 public:
  void Reset(const Config& config, const Fruit* fruits, uint32_t count, const FaultSpec& fault);

  // Actuators, held until changed.
  void SetLaser(bool on) { laser_ = on; }
  void SetLensStepRate(int32_t steps_per_s) { lens_rate_ = steps_per_s; }
  void SetServoAngle(float deg) { servo_target_ = deg; }
  void MoveGantry(const float target_mm[3]);

  // Advances the model by dt seconds.
  void Advance(float dt_s);

  // What an operator or the world does to the machine, at any time (the
  // randomised tests): the e-stop chain opened (false) or closed again, and
  // something crossing the beams for `ms` (debris, a finger, a noisy
  // receiver), whatever the fruit does.
  void SetInterlock(bool ok) { operator_interlock_ok_ = ok; }
  // The glitch shows from the next Advance() on, for `ms` of plant time.
  void GlitchBeams(uint32_t ms) { glitch_us_ = ms * 1000u; }
  bool ReadPin(controller::Pin pin) const;

  float time_s() const { return time_s_; }
  const float* gantry_mm() const { return position_; }
  const float* gantry_velocity_mm_s() const { return velocity_; }
  float lens_mm() const { return lens_mm_; }
  float servo_deg() const { return servo_deg_; }
  bool laser() const { return laser_; }
  const FruitLog& log(uint32_t fruit) const { return log_[fruit < kMaxFruit ? fruit : 0]; }
  // Laser-on time with no stem in the groove and no fruit falling, s (a
  // miss or a stray pulse; the fall from parting to the beams is expected).
  float stray_laser_s() const { return stray_laser_s_; }
  // Laser-on time after the e-stop opened, s: at most one tick.
  float laser_after_estop_s() const { return laser_after_estop_s_; }

 private:
  int StemInGroove() const;  // the fruit whose stem is trapped, or -1
  bool TrapperClosed() const;

  Config config_;
  Fruit fruits_[kMaxFruit] = {};
  FruitLog log_[kMaxFruit] = {};
  uint32_t count_ = 0;
  FaultSpec fault_;
  float time_s_ = 0.0f;
  float position_[3] = {}, velocity_[3] = {}, target_[3] = {};
  float lens_mm_ = 0.0f;
  int32_t lens_rate_ = 0;
  float servo_deg_ = 90.0f, servo_target_ = 90.0f;
  bool laser_ = false;
  float stray_laser_s_ = 0.0f;
  float laser_after_estop_s_ = 0.0f;
  int falling_ = -1;             // the fruit in free fall, or -1
  float fall_s_ = 0.0f;          // time since it parted
  float cut_started_s_ = -1.0f;  // when the laser came on at the current stem
  bool beam_broken_ = false;
  bool estop_open_ = false;
  bool operator_interlock_ok_ = true;
  uint32_t glitch_us_ = 0;  // beams read broken for this much longer
};

}  // namespace stemcut::plant
