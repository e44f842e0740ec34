// Numbered alarm codes, in one table that host tools read too (stemcut
// status prints these texts). A code's number never changes meaning; new
// codes are added at the end.
#pragma once

#include <cstdint>

namespace stemcut::controller {

#define STEMCUT_ALARMS(X)                                                                      \
  X(0, kNone, "no alarm")                                                                      \
  X(1, kNotHomed, "not homed since power-up or reset: send home")                              \
  X(2, kInterlockOpen, "interlock or e-stop chain open")                                       \
  X(3, kHomeSwitchNotFound, "lens homing did not reach the limit switch in time")              \
  X(4, kHomePullOffFailed, "lens pull-off did not clear the limit switch in time")             \
  X(5, kBeamBlockedBeforeCut, "a fruit beam was broken before the cut (dead emitter, debris)") \
  X(6, kCutTimeout, "laser on-time limit reached without the fruit falling")                   \
  X(7, kMoveTimeout, "the gantry did not reach its target in time")                            \
  X(8, kStopped, "stopped by command during a cycle")

enum class Alarm : uint8_t {
#define STEMCUT_ALARM_ENUM(number, name, text) name = number,
  STEMCUT_ALARMS(STEMCUT_ALARM_ENUM)
#undef STEMCUT_ALARM_ENUM
};

// The alarm's text; "unknown alarm" for numbers not in the table.
const char* ToString(Alarm alarm);

}  // namespace stemcut::controller
