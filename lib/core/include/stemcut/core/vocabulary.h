// The data vocabulary: every column name stemcut reads or writes, in one place.
// data/README.md documents the same names with their meaning and units.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace stemcut {

// Column names. A unit suffix is part of the name (`_mm`, `_s`, `_mm_s`, `_mm2_s`).
namespace col {
inline constexpr std::string_view kTrialId = "trial_id";
inline constexpr std::string_view kSession = "session";
inline constexpr std::string_view kExperiment = "experiment";
inline constexpr std::string_view kSpotDiameter = "spot_diameter_mm";
inline constexpr std::string_view kLateralSpeed = "lateral_speed_mm_s";
inline constexpr std::string_view kStemDiameter = "stem_diameter_mm";
inline constexpr std::string_view kPierceTime = "pierce_time_s";
inline constexpr std::string_view kCutTime = "cut_time_s";
inline constexpr std::string_view kPierceVelocity = "pierce_velocity_mm_s";
inline constexpr std::string_view kPierceConstant = "pierce_constant_mm2_s";
inline constexpr std::string_view kCutVelocity = "cut_velocity_mm_s";
inline constexpr std::string_view kVideo = "video";
inline constexpr std::string_view kNotes = "notes";
inline constexpr std::string_view kN = "n";
// Every column above, in the order data/README.md lists them (a test holds
// the page to this list).
inline constexpr std::array<std::string_view, 14> kAll = {
    kTrialId,    kSession, kExperiment,     kSpotDiameter,   kLateralSpeed, kStemDiameter,
    kPierceTime, kCutTime, kPierceVelocity, kPierceConstant, kCutVelocity,  kVideo,
    kNotes,      kN};
// Output columns the table reader also understands (documented with
// `stemcut tabulate`): `level` marks the rows of `tabulate --per-trial`'s
// CSV, "setting" (a summary of the file's trials: skipped when read back)
// or "trial"; `source` says whether a setting row is "published" or from
// "trials" (ignored when read).
inline constexpr std::string_view kLevel = "level";
inline constexpr std::string_view kSource = "source";
inline constexpr std::string_view kLevelSetting = "setting";
inline constexpr std::string_view kLevelTrial = "trial";
}  // namespace col

// Suffixes appended to a quantity's name for its summary statistics.
namespace suffix {
inline constexpr std::string_view kSd = "_sd";
inline constexpr std::string_view kCi95Lo = "_ci95_lo";
inline constexpr std::string_view kCi95Hi = "_ci95_hi";
// Published summary rows: the value recomputed from the published means, the
// interval it spans given the table's rounding, and whether it agrees.
inline constexpr std::string_view kRecomputed = "_recomputed";
inline constexpr std::string_view kRecomputedLo = "_recomputed_lo";
inline constexpr std::string_view kRecomputedHi = "_recomputed_hi";
inline constexpr std::string_view kAgrees = "_agrees";
}  // namespace suffix

// The kind of trial. Each experiment answers one question of the study.
enum class Experiment {
  kLateralSpeed,  // cut trials sweeping the lateral laser speed (paper Table I)
  kSpotCoarse,    // pierce trials, coarse spot-diameter sweep (paper Table II)
  kSpotFine,      // pierce trials, fine spot-diameter sweep (paper Table III)
  kHarvest,       // cut trials on the harvester itself
};
// Spot sweeps measure pierce times; lateral_speed and harvest measure cut times.
constexpr bool MeasuresPierce(Experiment e) {
  return e == Experiment::kSpotCoarse || e == Experiment::kSpotFine;
}
inline constexpr std::array<Experiment, 4> kAllExperiments = {
    Experiment::kLateralSpeed, Experiment::kSpotCoarse, Experiment::kSpotFine,
    Experiment::kHarvest};

const char* ToString(Experiment experiment);
// Returns false (and leaves *experiment untouched) for an unknown name.
bool FromString(std::string_view name, Experiment* experiment);
// "lateral_speed, spot_coarse, spot_fine, harvest", for error messages.
std::string ExperimentNamesList();

// Per-trial quantities: measured (stem diameter, times) and derived.
enum class Quantity {
  kStemDiameter,    // φ_s, mm, measured against a calibrated ruler
  kPierceTime,      // t_p, s, laser on to beam emerging behind the stem
  kCutTime,         // t_c, s, laser on to fruit detaching
  kPierceVelocity,  // v_p = φ_s / t_p, mm/s
  kPierceConstant,  // C_p = v_p · φ_ls, mm²/s
  kCutVelocity,     // v_c = φ_s / t_c, mm/s
};
inline constexpr int kQuantityCount = 6;
inline constexpr std::array<Quantity, kQuantityCount> kAllQuantities = {
    Quantity::kStemDiameter,   Quantity::kPierceTime,     Quantity::kCutTime,
    Quantity::kPierceVelocity, Quantity::kPierceConstant, Quantity::kCutVelocity};

constexpr int Index(Quantity q) {
  return static_cast<int>(q);
}
// The column name of a quantity, e.g. "pierce_constant_mm2_s".
std::string_view ColumnName(Quantity q);
// Its symbol and unit for a page a person reads, e.g. "C_p (mm²/s)".
std::string_view Label(Quantity q);
bool FromString(std::string_view name, Quantity* q);
// Derived quantities are computed from measured ones.
constexpr bool IsDerived(Quantity q) {
  return q == Quantity::kPierceVelocity || q == Quantity::kPierceConstant ||
         q == Quantity::kCutVelocity;
}

template <typename T>
using PerQuantity = std::array<std::optional<T>, kQuantityCount>;

}  // namespace stemcut
