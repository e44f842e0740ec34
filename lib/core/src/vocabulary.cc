#include "stemcut/core/vocabulary.h"

#include "stemcut/core/enum_names.h"

namespace stemcut {

const char* ToString(Experiment experiment) {
  switch (experiment) {
    case Experiment::kLateralSpeed:
      return "lateral_speed";
    case Experiment::kSpotCoarse:
      return "spot_coarse";
    case Experiment::kSpotFine:
      return "spot_fine";
    case Experiment::kHarvest:
      return "harvest";
  }
  return "unknown";
}

bool FromString(std::string_view name, Experiment* experiment) {
  return FromStringIn(kAllExperiments, name, experiment);
}

std::string ExperimentNamesList() {
  std::string out;
  for (Experiment e : kAllExperiments) {
    if (!out.empty()) out += ", ";
    out += ToString(e);
  }
  return out;
}

std::string_view Label(Quantity q) {
  switch (q) {
    case Quantity::kStemDiameter:
      return "φ_s (mm)";
    case Quantity::kPierceTime:
      return "t_p (s)";
    case Quantity::kCutTime:
      return "t_c (s)";
    case Quantity::kPierceVelocity:
      return "v_p (mm/s)";
    case Quantity::kPierceConstant:
      return "C_p (mm²/s)";
    case Quantity::kCutVelocity:
      return "v_c (mm/s)";
  }
  return "?";
}

std::string_view ColumnName(Quantity q) {
  switch (q) {
    case Quantity::kStemDiameter:
      return col::kStemDiameter;
    case Quantity::kPierceTime:
      return col::kPierceTime;
    case Quantity::kCutTime:
      return col::kCutTime;
    case Quantity::kPierceVelocity:
      return col::kPierceVelocity;
    case Quantity::kPierceConstant:
      return col::kPierceConstant;
    case Quantity::kCutVelocity:
      return col::kCutVelocity;
  }
  return "unknown";
}

bool FromString(std::string_view name, Quantity* q) {
  for (Quantity candidate : kAllQuantities) {
    if (name == ColumnName(candidate)) {
      *q = candidate;
      return true;
    }
  }
  return false;
}

}  // namespace stemcut
