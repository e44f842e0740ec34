// Ground truth of a video's events and the accuracy of detected times against it.
//
// Error unit: one frame interval at the event (the interval before the
// detected frame), and for detach the larger of that and 10 ms, since the
// release itself is inferred from the fall. The estimate compared is
// refined_time_s where there is one, else time_s.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "stemcut/core/output_table.h"
#include "stemcut/video/timing.h"

namespace stemcut::video {

// The truth beside a synthetic video, <video stem>.truth.json.
struct VideoTruth {
  std::optional<double> laser_on_s, pierce_s, detach_s, laser_off_s;
  double fps = 0.0;
  bool vfr = false;
  std::string codec;
  std::string description;

  std::optional<double> at(EventKind k) const;
  nlohmann::json ToJson() const;
  // Throws InputError naming `file` when the JSON is not a truth file.
  static VideoTruth FromJson(const nlohmann::json& j, const std::string& file);
};

// Where the truth of `video_path` lives: same directory, extension replaced
// by ".truth.json".
std::string TruthPathFor(const std::string& video_path);

struct EventAccuracy {
  EventKind kind = EventKind::kLaserOn;
  int truths = 0;            // videos where the event happens
  int detected = 0;          // of those, detected
  int within_one = 0;        // of those, within one unit of the truth
  int beyond_two = 0;        // of those, more than two units off
  int false_positives = 0;   // detected in a video where it does not happen
  double worst_units = 0.0;  // largest error, in units
  std::string worst_video;   // where the largest error is
};

struct AccuracyReport {
  std::array<EventAccuracy, 4> events;  // by EventKind
  int videos = 0;

  // ≥ 95% within one unit, none beyond two, no false positives, no misses.
  bool Passes() const;
  OutputTable ToTable() const;
};

// Compares each video's detected events with its truth (same order).
AccuracyReport MeasureAccuracy(const std::vector<VideoTiming>& timings,
                               const std::vector<VideoTruth>& truths);

}  // namespace stemcut::video
