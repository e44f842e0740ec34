// Compile-time limits of the controller logic, each with its unit and why.
// The parameter limits (laser on-time, spot, speeds, angles) live in
// stemcut/params/limits.h and are shared with the host tools; a parameter set
// can tighten them, never loosen them.
#pragma once

#include <cstdint>

#include "stemcut/params/limits.h"

namespace stemcut::controller::config {

// Control tick, ms (1 kHz SysTick). Every safety reaction happens within one tick.
inline constexpr uint32_t kTickMs = 1;
// Lens homing: seek speed toward the switch, mm/s, and the longest seek, ms.
// The stroke is 5 mm (limits::kMaxLateralStrokeMm); at 10 mm/s a seek that
// has not met the switch after 1.0 s (10 mm) never will.
inline constexpr float kHomeSeekSpeedMmS = 10.0f;
inline constexpr uint32_t kHomeSeekTimeoutMs = 1000;
// Pull-off: back off the switch at 2 mm/s; it must clear within 1 mm (500 ms).
inline constexpr float kHomePullOffSpeedMmS = 2.0f;
inline constexpr uint32_t kHomePullOffTimeoutMs = 500;
// Trapper servo, which reports no position: the time it is given to travel
// between open and closed, and to settle. It is the travel at the slowest
// speed the trapper's servo is specified for (kTrapperMinSpeedDegS; a mini
// servo turns 60° in about 0.1 s, 600 °/s, so half that), plus
// kTrapperSettleMarginMs for it to come to rest, and never less than
// kTrapperSettleMs. The laser waits for it (S2): a 30° trapper waits 250 ms,
// a 180° one 700 ms.
inline constexpr uint32_t kTrapperSettleMs = 250;
inline constexpr float kTrapperMinSpeedDegS = 300.0f;
inline constexpr uint32_t kTrapperSettleMarginMs = 100;
// Longest gantry move before kMoveTimeout, ms: 480 mm at the slowest
// plausible 200 mm/s plus margin.
inline constexpr uint32_t kMoveTimeoutMs = 4000;
// Retract after the rise, mm along -y: brings the fruit's stem into the V-groove.
inline constexpr float kRetractMm = 25.0f;
// Lens stage: 1.8° stepper, 16 microsteps, GT2 belt on a 20-tooth pulley
// (40 mm/rev): 3200 / 40 = 80 steps/mm. At the fastest sweep
// (limits::kMaxLateralSpeedMmS, 150 mm/s) that is a 12 kHz step rate.
inline constexpr float kLensStepsPerMm = 80.0f;
// Gantry travel from its home corner, mm: x 480 (the harvester's working
// stroke), y and z 300 (the frame; assumed). Every pose of a cycle must lie
// in [0, travel]: SetTargets refuses targets that would leave it.
inline constexpr float kGantryTravelMm[3] = {480.0f, 300.0f, 300.0f};
// Gantry axis limits the board build profiles its moves with (belt-driven
// axes on closed-loop steppers; z slower, it lifts the tool), mm/s and mm/s².
// The simulator's plant moves with the same limits unless its scene gives others.
inline constexpr float kGantryMaxSpeedMmS[3] = {250.0f, 250.0f, 200.0f};
inline constexpr float kGantryMaxAccelMmS2[3] = {1500.0f, 1500.0f, 1200.0f};
// Gantry drives: 1600 steps/rev on a 20-tooth GT2 pulley (40 mm/rev); at
// 250 mm/s that is a 10 kHz step rate.
inline constexpr float kGantryStepsPerMm = 40.0f;
// Harvest targets one start command can carry.
inline constexpr uint32_t kMaxTargets = 32;

}  // namespace stemcut::controller::config
