#include "stemcut/video/accuracy.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "stemcut/core/error.h"
#include "stemcut/video/sequence.h"

namespace stemcut::video {

std::optional<double> VideoTruth::at(EventKind k) const {
  switch (k) {
    case EventKind::kLaserOn:
      return laser_on_s;
    case EventKind::kPierce:
      return pierce_s;
    case EventKind::kDetach:
      return detach_s;
    case EventKind::kLaserOff:
      return laser_off_s;
  }
  return std::nullopt;
}

nlohmann::json VideoTruth::ToJson() const {
  return {{"schema", "stemcut.video_truth/1"},
          {"laser_on_s", OptionalJson(laser_on_s)},
          {"pierce_s", OptionalJson(pierce_s)},
          {"detach_s", OptionalJson(detach_s)},
          {"laser_off_s", OptionalJson(laser_off_s)},
          {"fps", fps},
          {"vfr", vfr},
          {"codec", codec},
          {"description", description}};
}

VideoTruth VideoTruth::FromJson(const nlohmann::json& j, const std::string& file) {
  if (!j.is_object() || j.value("schema", "") != "stemcut.video_truth/1") {
    throw InputError(InFile(file), "not a video truth file (schema stemcut.video_truth/1)");
  }
  VideoTruth t;
  try {
    t.laser_on_s = OptionalFromJson(j, "laser_on_s");
    t.pierce_s = OptionalFromJson(j, "pierce_s");
    t.detach_s = OptionalFromJson(j, "detach_s");
    t.laser_off_s = OptionalFromJson(j, "laser_off_s");
    t.fps = j.at("fps").get<double>();
    t.vfr = j.at("vfr").get<bool>();
    t.codec = j.at("codec").get<std::string>();
    t.description = j.value("description", "");
  } catch (const nlohmann::json::exception& e) {
    throw InputError(InFile(file), std::string("bad truth field: ") + e.what());
  }
  return t;
}

std::string TruthPathFor(const std::string& video_path) {
  std::filesystem::path p(video_path);
  // An image sequence's truth sits in its directory.
  if (IsImageSequencePath(video_path)) {
    std::error_code ec;
    const auto dir = std::filesystem::is_directory(p, ec) ? p : p.parent_path();
    return (dir / "truth.json").string();
  }
  p.replace_extension(".truth.json");
  return p.string();
}

bool AccuracyReport::Passes() const {
  for (const EventAccuracy& e : events) {
    if (e.truths == 0) continue;
    if (e.detected < e.truths || e.beyond_two > 0 || e.false_positives > 0) return false;
    if (e.within_one < 0.95 * e.truths) return false;
  }
  return true;
}

OutputTable AccuracyReport::ToTable() const {
  OutputTable t;
  t.columns = {
      "event",          "videos_with_event", "detected",    "within_1_unit",  "share_within_1_unit",
      "beyond_2_units", "worst_error_units", "worst_video", "false_positives"};
  for (const EventAccuracy& e : events) {
    t.AddRow(
        {std::string(ToString(e.kind)), static_cast<long long>(e.truths),
         static_cast<long long>(e.detected), static_cast<long long>(e.within_one),
         e.truths ? Cell(static_cast<double>(e.within_one) / e.truths) : Cell(std::monostate{}),
         static_cast<long long>(e.beyond_two), e.worst_units, e.worst_video,
         static_cast<long long>(e.false_positives)});
  }
  return t;
}

AccuracyReport MeasureAccuracy(const std::vector<VideoTiming>& timings,
                               const std::vector<VideoTruth>& truths) {
  AccuracyReport report;
  report.videos = static_cast<int>(timings.size());
  for (EventKind k : kEventKinds) report.events[static_cast<int>(k)].kind = k;
  for (size_t v = 0; v < timings.size() && v < truths.size(); ++v) {
    for (EventKind k : kEventKinds) {
      EventAccuracy& acc = report.events[static_cast<int>(k)];
      const std::optional<double> truth = truths[v].at(k);
      const auto& detected = timings[v].at(k).event;
      if (!truth) {
        if (detected) ++acc.false_positives;
        continue;
      }
      ++acc.truths;
      if (!detected) {
        ++acc.beyond_two;  // a miss counts as beyond any tolerance
        continue;
      }
      ++acc.detected;
      double unit = detected->time_hi_s - detected->time_lo_s;
      if (!(unit > 0.0)) unit = timings[v].median_frame_interval_s;
      if (k == EventKind::kDetach) unit = std::max(unit, 0.010);
      const double estimate = detected->refined_time_s.value_or(detected->time_s);
      const double error = std::abs(estimate - *truth) / unit;
      if (error <= 1.0) ++acc.within_one;
      if (error > 2.0) ++acc.beyond_two;
      if (error > acc.worst_units) {
        acc.worst_units = error;
        acc.worst_video = timings[v].path;
      }
    }
  }
  return report;
}

}  // namespace stemcut::video
