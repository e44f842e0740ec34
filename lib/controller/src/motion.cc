#include "stemcut/controller/motion.h"

#include <cmath>

namespace stemcut::controller {

void StepToward(const AxisLimits& limits, float target_mm, float dt_s, float* position_mm,
                float* velocity_mm_s) {
  const float distance = target_mm - *position_mm;
  const float stop_speed = std::sqrt(2.0f * limits.max_accel_mm_s2 * std::fabs(distance));
  float wanted = stop_speed < limits.max_speed_mm_s ? stop_speed : limits.max_speed_mm_s;
  if (distance < 0.0f) wanted = -wanted;
  const float dv_max = limits.max_accel_mm_s2 * dt_s;
  float dv = wanted - *velocity_mm_s;
  if (dv > dv_max) dv = dv_max;
  if (dv < -dv_max) dv = -dv_max;
  *velocity_mm_s += dv;
  float step = *velocity_mm_s * dt_s;
  if ((distance >= 0.0f && step >= distance) || (distance <= 0.0f && step <= distance)) {
    step = distance;
    if (std::fabs(*velocity_mm_s) <= dv_max) *velocity_mm_s = 0.0f;
  }
  *position_mm += step;
}

}  // namespace stemcut::controller
