#include "stemcut/trials/trial.h"

namespace stemcut {

DerivedQuantities Derive(const Trial& trial) {
  DerivedQuantities d;
  if (trial.pierce_time_s) {
    d.pierce_velocity_mm_s = trial.stem_diameter_mm / *trial.pierce_time_s;
    d.pierce_constant_mm2_s = *d.pierce_velocity_mm_s * trial.spot_diameter_mm;
  }
  if (trial.cut_time_s) d.cut_velocity_mm_s = trial.stem_diameter_mm / *trial.cut_time_s;
  return d;
}

PerQuantity<double> QuantitiesOf(const Trial& trial) {
  const DerivedQuantities d = Derive(trial);
  PerQuantity<double> q;
  q[Index(Quantity::kStemDiameter)] = trial.stem_diameter_mm;
  q[Index(Quantity::kPierceTime)] = trial.pierce_time_s;
  q[Index(Quantity::kCutTime)] = trial.cut_time_s;
  q[Index(Quantity::kPierceVelocity)] = d.pierce_velocity_mm_s;
  q[Index(Quantity::kPierceConstant)] = d.pierce_constant_mm2_s;
  q[Index(Quantity::kCutVelocity)] = d.cut_velocity_mm_s;
  return q;
}

}  // namespace stemcut
