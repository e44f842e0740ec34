// The data checks made before a fit: one table of rules, each with the key
// used in JSON, manifests (`exclude`) and the docs, the kind of item it flags,
// its threshold with the unit, and what it means. Outputs, help and docs are
// generated from this table.
//
// A flag never changes a number by itself: flagged items stay in the data
// unless the manifest excludes them (with a written reason), and
// `stemcut run --strict` stops at the first stage that raises one.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace stemcut {

// X(enumerator, key, item, threshold, unit, meaning)
#define STEMCUT_DATA_CHECKS(X)                                                                     \
  X(kWeakEvent, "weak_event", "video", 0.35, "of the study's median score",                        \
    "an event's score (step over noise) is below this fraction of the median score of the same "   \
    "event over the study's videos (at least 3): its region or its time is doubtful")              \
  X(kEventOrder, "event_order", "video", 0.0, "s",                                                 \
    "events out of physical order: pierce or detach at or before laser_on, or detach before "      \
    "pierce")                                                                                      \
  X(kExitLitAtLaserOn, "exit_lit_at_laser_on", "video", 0.5, "of the pierce's step",               \
    "the exit region rose by this fraction of the pierce's step within 50 ms of laser_on: light "  \
    "through the stem comes only after it, so the region sees the glow, its spill or smoke and "   \
    "the pierce time may be wrong")                                                                \
  X(kShortDuration, "short_duration", "video", 3.0, "frame intervals",                             \
    "pierce or detach fewer than this many frames after laser_on: the video does not resolve "     \
    "the duration (one frame is a third of it or more)")                                           \
  X(kTrialOutlier, "trial_outlier", "trial", 4.0, "robust sd",                                     \
    "ln C_p lies this many robust standard deviations from the median of the other trials of its " \
    "setting (session and spot diameter, at least 2 others); the spread is 1.4826 MAD of these "   \
    "differences pooled over every setting of the data (at least 10), and never less than 0.03")   \
  X(kSettingOutlier, "setting_outlier", "setting", 4.0, "robust sd",                               \
    "the median ln C_p of a setting departs this far from what the other sessions at the same "    \
    "spot diameter predict once each session's own level is taken out (median polish over the "    \
    "spot diameters that at least 2 sessions tested, each session at least 3): a whole setting "   \
    "timed or recorded differently; the spread is the larger of 1.4826 MAD of these residuals "    \
    "and what the trials' own scatter gives")                                                      \
  X(kImplausibleDuration, "implausible_duration", "trial", 10.0, "times the study's median C_p",   \
    "C_p = stem x spot / pierce time lies more than this factor from the median of the study's "   \
    "trials (at least 5): across the paper's whole spot range (0.09 to 3.79 mm) C_p varies "       \
    "7-fold, "                                                                                     \
    "so such a time is not a pierce of that stem at that spot (a wrong video, trial or unit)")

enum class DataCheck {
#define STEMCUT_X(name, key, item, threshold, unit, meaning) name,
  STEMCUT_DATA_CHECKS(STEMCUT_X)
#undef STEMCUT_X
};

struct DataCheckInfo {
  DataCheck check;
  std::string_view key;
  std::string_view item;  // "video", "trial" or "setting"
  double threshold;
  std::string_view unit;
  std::string_view meaning;
};

inline constexpr DataCheckInfo kDataChecks[] = {
#define STEMCUT_X(name, key, item, threshold, unit, meaning) \
  {DataCheck::name, key, item, threshold, unit, meaning},
    STEMCUT_DATA_CHECKS(STEMCUT_X)
#undef STEMCUT_X
};

constexpr const DataCheckInfo& InfoOf(DataCheck check) {
  return kDataChecks[static_cast<int>(check)];
}

// One flagged item.
struct DataFlag {
  DataCheck check = DataCheck::kWeakEvent;
  std::string item;    // the video's path or the trial's id
  std::string detail;  // one line: the values behind the flag

  std::string key() const { return std::string(InfoOf(check).key); }
  // "setting_outlier: trial t17: ln C_p 6.1 robust z from its setting ..."
  std::string Text() const {
    return key() + ": " + std::string(InfoOf(check).item) + " " + item + ": " + detail;
  }
};

}  // namespace stemcut
