// Timing of laser-on, pierce, detach and laser-off in one trial video.
//
// The detection runs on the cell grid of VideoFeatures (one decode pass):
//
//  1. Global gain. Each frame's luma is divided by its gain, the median cell
//     luma over the median of the baseline frames, so 100/120 Hz flicker and
//     auto-exposure dips (which scale the whole frame) cancel.
//  2. Baseline. The first baseline_s of the video (at least 5 frames) show the
//     scene before the laser fires; each cell's median there is its baseline
//     and the spread of all cells about theirs is the noise sigma.
//  3. Regions, unless given. spot: the cells whose gain-corrected luma rises
//     first and most (the glow). exit: cells on the beam line beside the spot
//     that light up later (light emerging behind the stem). fruit: the largest
//     red (Cr - Cb) blob below the spot in the baseline frames.
//  4. Events. laser_on: first frame whose largest spot-cell rise exceeds the
//     on threshold in it and the next frame, walked back over frames that
//     already show 40% of the step (inter-frame codecs leak a faint trace of a
//     sudden change into the frames before it; that trace is not the event).
//     laser_off: after laser_on, the first of three frames below 70% of the
//     glow's plateau (a saturated glow falls only to about half its rise).
//     pierce: between laser_on and laser_off, the same step test on the exit
//     region, against the level just after laser_on (so glow spill is not
//     mistaken for a pierce). detach: the fruit's top edge (sub-cell, from the
//     red mass per grid row) moving down beyond the shake seen at rest and
//     still moving in the next frame.
//  5. Refinement of detach. A fruit that lets go falls from rest, so its drop
//     d(t) = a/2 (t - t0)^2 and sqrt(d) is linear in t: a straight-line fit of
//     sqrt(d) on the frames of the fall gives the release time t0 between
//     frames. With fewer than two usable frames the bracket's midpoint is used
//     and the method says so.
//
// Times are presentation timestamps from the container. An event that does not
// happen is reported as absent with the reason, never guessed.
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "stemcut/video/features.h"

namespace stemcut::video {

enum class EventKind { kLaserOn, kPierce, kDetach, kLaserOff };
inline constexpr std::array<EventKind, 4> kEventKinds = {EventKind::kLaserOn, EventKind::kPierce,
                                                         EventKind::kDetach, EventKind::kLaserOff};
const char* ToString(EventKind kind);  // "laser_on", "pierce", "detach", "laser_off"
bool FromString(std::string_view name, EventKind* kind);

enum class RoiKind { kSpot, kExit, kFruit };
inline constexpr std::array<RoiKind, 3> kRoiKinds = {RoiKind::kSpot, RoiKind::kExit,
                                                     RoiKind::kFruit};
const char* ToString(RoiKind kind);  // "spot", "exit", "fruit"
bool FromString(std::string_view name, RoiKind* kind);

// Every number the detector decides with, in one table:
// X(field, default, min, max, unit, meaning), bounds inclusive. The
// TimingOptions fields, their check, the JSON of the effective settings (and
// so the cache key), the YAML keys of a timing config and the table in
// docs/timing.md all come from it.
#define STEMCUT_TIMING_SETTINGS(X)                                                                 \
  X(baseline_s, 0.2, 0.001, 60.0, "s",                                                             \
    "length of the scene before the laser fires that serves as baseline (at least 5 frames)")      \
  X(on_min_rise, 40.0, 1.0, 254.0, "luma levels",                                                  \
    "smallest rise of gain-corrected luma over baseline that counts as glow")                      \
  X(exit_min_rise, 30.0, 1.0, 254.0, "luma levels",                                                \
    "smallest rise that counts as light emerging behind the stem")                                 \
  X(exit_min_step, 12.0, 1.0, 254.0, "luma levels",                                                \
    "a smaller rise than exit_min_rise still counts as light emerging when it is sudden: this "    \
    "much within 3 frames over the level just before it, held, and threshold_sigmas of that "      \
    "level's own noise (the glow's flicker in its spill)")                                         \
  X(exit_mirror_fraction, 0.5, 0.0, 1.0, "of the step",                                            \
    "an automatic exit in the glow's halo: the cell mirrored across the glow's core must rise by " \
    "less than this fraction of the candidate's step at the same frames (a blooming glow "         \
    "brightens both sides, light through the stem one)")                                           \
  X(threshold_sigmas, 8.0, 1.0, 100.0, "noise sigmas",                                             \
    "every rise threshold is at least this many noise sigmas above baseline")                      \
  X(min_noise_sigma, 0.5, 0.01, 50.0, "luma levels",                                               \
    "the noise sigma is never taken below this (8-bit rounding alone gives 0.29)")                 \
  X(restless_gain, 1.5, 0.0, 10.0, "of the baseline swing",                                        \
    "a cell whose baseline swings (an edge under shake, a flickering light) must rise by this "    \
    "multiple of its largest swing at rest, less restless_free_sigmas, on top of the threshold")   \
  X(restless_free_sigmas, 4.0, 0.0, 100.0, "noise sigmas",                                         \
    "the part of a cell's swing at rest that plain noise explains and costs nothing")              \
  X(onset_merge_s, 0.01, 0.0, 1.0, "s",                                                            \
    "cells whose rise starts this close together (at least 2 frames) start with one event: the "   \
    "glow's cells, and the cells lit with the glow that are not exit light")                       \
  X(step_walkback_fraction, 0.4, 0.05, 0.95, "of the step",                                        \
    "a step is moved back over earlier frames that already show this fraction of it (inter-frame " \
    "codecs leak a faint trace of a sudden change into the frames before it)")                     \
  X(step_floor_sigmas, 4.0, 0.0, 100.0, "noise sigmas",                                            \
    "a step is moved back only over frames this many noise sigmas above baseline")                 \
  X(step_base_frames, 8.0, 3.0, 1000.0, "frames",                                                  \
    "a step is measured from the median of up to this many frames before it (the frame just "      \
    "before left out), not from the baseline alone: light that rose after the baseline and held "  \
    "is not part of the step")                                                                     \
  X(plateau_s, 0.1, 0.001, 10.0, "s",                                                              \
    "the glow's plateau is its median level over this long from laser_on (at least 3 frames)")     \
  X(off_fraction, 0.7, 0.05, 0.95, "of the plateau's rise",                                        \
    "laser_off: the glow falls below this fraction of its plateau's rise over baseline (a "        \
    "saturated glow falls to about half its rise, not to the baseline)")                           \
  X(off_hold_frames, 3.0, 1.0, 100.0, "frames",                                                    \
    "laser_off needs the glow below off_fraction for this many frames in a row")                   \
  X(glow_spill_s, 0.05, 0.0, 1.0, "s",                                                             \
    "light reaching the exit region this soon after laser_on (at least 2 frames) is the glow's "   \
    "spill, not a pierce; the pierce's level is measured over as long")                            \
  X(fall_lead_s, 0.015, 0.0, 1.0, "s",                                                             \
    "the fall starts this long before the detach frame (a fruit falling from rest takes 10-20 ms " \
    "to drop the fall_min_px that mark it): a pierce is looked for only before then, and an "      \
    "automatic exit must have risen before then, and before the frame before the detach frame")    \
  X(fall_min_px, 2.0, 0.01, 1000.0, "pixels",                                                      \
    "smallest drop of the fruit's top edge that counts as falling, beyond its shake at rest")      \
  X(fall_noise_sigmas, 4.0, 0.0, 100.0, "edge sigmas",                                             \
    "the shake allowance: this many sigmas of the fruit edge's position at rest")                  \
  X(min_edge_sigma_px, 0.1, 0.001, 100.0, "pixels",                                                \
    "the fruit edge's shake at rest is never taken below this (sub-pixel edges still jitter)")     \
  X(gone_mass_fraction, 0.3, 0.01, 0.99, "of the red mass at rest",                                \
    "the fruit has left the tracking band when less than this fraction of its red remains")        \
  X(red_min, 30.0, 1.0, 254.0, "Cr - Cb levels",                                                   \
    "smallest redness (Cr - Cb) of a cell that counts as fruit")                                   \
  X(ballistic_max_frames, 40.0, 2.0, 100000.0, "frames",                                           \
    "frames of the fall, from the detach frame, that the release-time fit uses at most")           \
  X(trial_preroll_s, 1.0, 0.01, 60.0, "s",                                                         \
    "split recordings: the scene kept before each laser cycle, the trial's baseline (at least "    \
    "baseline_s)")                                                                                 \
  X(trial_gap_s, 2.0, 0.05, 600.0, "s",                                                            \
    "split recordings: a laser cycle ends when no glow has been seen for this long")               \
  X(trial_max_s, 120.0, 1.0, 3600.0, "s",                                                          \
    "split recordings: a cycle still lit this long is ended, with a warning (bounds the memory)")  \
  X(trial_max_glow_fraction, 0.05, 0.0001, 1.0, "of the frame's cells",                            \
    "split recordings: a glow lights at most this fraction of the frame; a larger change is the "  \
    "scene changing between trials, not the laser")                                                \
  X(trial_rest_tau_s, 0.5, 0.01, 600.0, "s",                                                       \
    "split recordings: time constant with which the scene at rest follows slow changes between "   \
    "cycles (a new fruit, daylight)")

struct TimingOptions {
  // Regions in pixels of the decoded frame; a given region always wins over
  // the automatic one.
  std::optional<Roi> spot;
  std::optional<Roi> exit;
  std::optional<Roi> fruit;
  // Frame rate the scene was captured at, frames/s, for slow-motion files
  // stored at a lower rate (240 fps played back at 30): times are scaled by
  // stored/captured. 0 = times as stored.
  double capture_fps = 0.0;
#define STEMCUT_X(field, value, lo, hi, unit, meaning) double field = value;
  STEMCUT_TIMING_SETTINGS(STEMCUT_X)
#undef STEMCUT_X

  // The region of one kind (spot, exit or fruit).
  std::optional<Roi>& region(RoiKind kind);
  const std::optional<Roi>& region(RoiKind kind) const;
  // Sets each region `regions` holds (by RoiKind), over the current one.
  void SetRegions(const std::array<std::optional<Roi>, 3>& regions);

  bool Validate(std::string* error) const;
  // The factor every time of a video stored at `fps_nominal` is scaled by:
  // stored / captured with capture_fps, else 1.
  double TimeScale(double fps_nominal) const {
    return capture_fps > 0.0 && fps_nominal > 0.0 ? fps_nominal / capture_fps : 1.0;
  }
  // Stable JSON of every field (cache key, effective configuration).
  nlohmann::json ToJson() const;
  // The same settings as a `timing:` section of a config file
  // (ReadTimingConfig): regions as roi: {spot: [x, y, w, h], ...}.
  nlohmann::json ConfigJson() const;
};

// One row of STEMCUT_TIMING_SETTINGS, for help, config readers and docs.
struct TimingSettingInfo {
  std::string_view key;
  double default_value;
  double min, max;
  std::string_view unit;
  std::string_view meaning;
  double TimingOptions::*field;
};
inline constexpr TimingSettingInfo kTimingSettings[] = {
#define STEMCUT_X(field, value, lo, hi, unit, meaning) \
  {#field, value, lo, hi, unit, meaning, &TimingOptions::field},
    STEMCUT_TIMING_SETTINGS(STEMCUT_X)
#undef STEMCUT_X
};

struct Event {
  int64_t frame = 0;           // first frame that shows the event
  double time_s = 0.0;         // its presentation time
  double time_lo_s = 0.0;      // previous frame's presentation time (= time_s for frame 0)
  double time_hi_s = 0.0;      // = time_s: the event happened in (time_lo_s, time_hi_s]
  double score = 0.0;          // step size over noise sigma (how clear the event is)
  bool pts_estimated = false;  // the frame had no timestamp; time interpolated
  std::optional<double> refined_time_s;  // sub-frame estimate where the physics allows
  std::string refined_method;            // "ballistic_fit" or "bracket_mid" when refined
};

// An event set by hand (corrections.h).
struct ManualCorrection {
  std::optional<double> detected_time_s;  // what the detector said (none: it found no event)
  std::string who;
  std::string why;
};

struct EventResult {
  std::optional<Event> event;
  std::string reason;                          // why there is no event
  std::optional<ManualCorrection> correction;  // set by hand, replacing the detection
};

// One signal the detector thresholded, for review plots.
struct Signal {
  std::string name;           // e.g. "spot rise (luma)"
  std::vector<double> value;  // per frame, NaN where undefined
  double baseline = 0.0;
  double threshold = 0.0;  // the detection threshold, NaN when none
};

// Where a trial lies in a recording split into trials (trials.h).
struct TrialSpan {
  int index = 1;            // 1-based, in the order of the recording
  int64_t first_frame = 0;  // the recording's index of the trial's first frame
  int64_t frames = 0;       // frames in the trial
  double start_s = 0.0;     // times of its first and last frames (scaled)
  double end_s = 0.0;
};

struct VideoTiming {
  std::string path;
  // Set for one trial of a recording split into trials: then the event
  // frames are the recording's, `frames` counts the trial's frames and
  // frame_times_s[i] is frame trial->first_frame + i.
  std::optional<TrialSpan> trial;
  VideoInfo info;
  int64_t frames = 0;
  bool vfr = false;  // frame intervals vary beyond timestamp rounding
  double median_frame_interval_s = 0.0;
  double max_frame_gap_s = 0.0;    // largest interval between consecutive frames
  int64_t pts_unknown_frames = 0;  // frames whose timestamps were interpolated
  int64_t decode_errors = 0;
  double time_scale = 1.0;                 // stored/captured frame rate applied to every time
  std::array<std::optional<Roi>, 3> rois;  // by RoiKind; absent when none found
  std::array<bool, 3> roi_given{};         // by RoiKind: from the options
  std::array<EventResult, 4> events;       // by EventKind
  std::optional<double> pierce_time_s;     // pierce - laser_on
  std::optional<double> cut_time_s;        // detach (refined) - laser_on
  // How far the exit region had risen within 50 ms of laser_on, as a fraction
  // of the pierce's step over the baseline (absent without a pierce). Light
  // through the stem comes only with the pierce, so a large value means the
  // region sees the glow, its spill or smoke (data check exit_lit_at_laser_on).
  std::optional<double> exit_rise_at_laser_on;
  std::vector<std::string> warnings;
  std::vector<Signal> signals;        // spot, exit, fruit drop (not serialised)
  std::vector<double> frame_times_s;  // per frame, scaled (not serialised)

  const EventResult& at(EventKind k) const { return events[static_cast<int>(k)]; }
};

// The name a timing goes by in corrections, data-check flags and the review
// page: its path, and for trial k of a recording split into trials,
// "path#k".
std::string TimingName(const VideoTiming& timing);
// The file-name stem of a timing's plots: the video's stem, and for trial k
// of a recording "stem.trialk".
std::string TimingFileStem(const VideoTiming& timing);
// A trial's name read back: "path#k" into path and k. False when `name` does
// not end in '#' and a trial index.
bool ParseTrialName(const std::string& name, std::string* path, int* index);
// The recording's index of the timing's first frame: 0 for a video, the
// trial's first frame for a trial of a split recording.
inline int64_t FirstFrame(const VideoTiming& timing) {
  return timing.trial ? timing.trial->first_frame : 0;
}

// pierce_time_s (pierce - laser_on) and cut_time_s (detach, refined where it
// is, - laser_on) from the events, none where an event is missing.
void UpdateDurations(VideoTiming* timing);

// Detects the events in a decoded video. Throws InputError when a given ROI
// lies outside the frame.
VideoTiming DetectEvents(const VideoFeatures& features, const TimingOptions& options);

// Decodes and detects: ExtractFeatures + DetectEvents.
VideoTiming TimeVideo(const std::string& path, const TimingOptions& options,
                      const FeatureOptions& feature_options = {});

// The JSON object of one video (schema in docs of `stemcut time`), and back.
nlohmann::json ToJson(const VideoTiming& timing);
VideoTiming VideoTimingFromJson(const nlohmann::json& j);

}  // namespace stemcut::video
