// Point-to-point axis motion with a speed and an acceleration limit, one
// step of dt at a time.
//
// Each step the axis speeds up toward, or brakes down to, the fastest speed
// from which it can still stop on the target, v = √(2·a·d) for the distance
// d left, capped at the speed limit; the speed changes by at most a·dt per
// step, and a step that would pass the target lands on it. From rest this is
// the time-optimal trapezoid (or triangle, for short moves).
//
// The board build generates the gantry's step pulses from it; the plant
// model uses it for how the axis drives follow a target. Freestanding.
#pragma once

namespace stemcut::controller {

struct AxisLimits {
  float max_speed_mm_s = 250.0f;
  float max_accel_mm_s2 = 1500.0f;
};

// Advances *position_mm and *velocity_mm_s by dt_s toward target_mm.
void StepToward(const AxisLimits& limits, float target_mm, float dt_s, float* position_mm,
                float* velocity_mm_s);

}  // namespace stemcut::controller
