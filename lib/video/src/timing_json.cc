#include <fmt/format.h>

#include "stemcut/core/enum_names.h"
#include "stemcut/core/error.h"
#include "stemcut/core/number.h"
#include "stemcut/core/output_table.h"
#include "stemcut/video/timing.h"

namespace stemcut::video {

const char* ToString(EventKind kind) {
  switch (kind) {
    case EventKind::kLaserOn:
      return "laser_on";
    case EventKind::kPierce:
      return "pierce";
    case EventKind::kDetach:
      return "detach";
    case EventKind::kLaserOff:
      return "laser_off";
  }
  return "?";
}

bool FromString(std::string_view name, EventKind* kind) {
  return FromStringIn(kEventKinds, name, kind);
}

const char* ToString(RoiKind kind) {
  switch (kind) {
    case RoiKind::kSpot:
      return "spot";
    case RoiKind::kExit:
      return "exit";
    case RoiKind::kFruit:
      return "fruit";
  }
  return "?";
}

bool FromString(std::string_view name, RoiKind* kind) {
  return FromStringIn(kRoiKinds, name, kind);
}

std::optional<Roi>& TimingOptions::region(RoiKind kind) {
  switch (kind) {
    case RoiKind::kSpot:
      return spot;
    case RoiKind::kExit:
      return exit;
    case RoiKind::kFruit:
      break;
  }
  return fruit;
}

const std::optional<Roi>& TimingOptions::region(RoiKind kind) const {
  return const_cast<TimingOptions*>(this)->region(kind);
}

void TimingOptions::SetRegions(const std::array<std::optional<Roi>, 3>& regions) {
  for (RoiKind k : kRoiKinds) {
    if (const auto& r = regions[static_cast<int>(k)]) region(k) = r;
  }
}

bool TimingOptions::Validate(std::string* error) const {
  if (!(capture_fps == 0.0 || (capture_fps >= 1.0 && capture_fps <= 100000.0))) {
    *error =
        "capture_fps must be 0 (the container's timestamps are the scene's) or in [1, 100000] "
        "frames/s";
    return false;
  }
  for (const TimingSettingInfo& s : kTimingSettings) {
    const double v = this->*s.field;
    if (v >= s.min && v <= s.max) continue;  // false for NaN
    *error = fmt::format("{} must be in [{:g}, {:g}] {}, got {:g}", s.key, s.min, s.max, s.unit, v);
    return false;
  }
  if (trial_preroll_s < baseline_s) {
    *error = fmt::format(
        "trial_preroll_s ({:g} s) must be at least baseline_s ({:g} s): each trial's baseline "
        "comes from its preroll",
        trial_preroll_s, baseline_s);
    return false;
  }
  return true;
}

nlohmann::json TimingOptions::ToJson() const {
  auto roi = [](const std::optional<Roi>& r) -> nlohmann::json {
    return r ? nlohmann::json(r->ToString()) : nlohmann::json(nullptr);
  };
  nlohmann::json j = {{"roi_spot", roi(spot)},
                      {"roi_exit", roi(exit)},
                      {"roi_fruit", roi(fruit)},
                      {"capture_fps", capture_fps}};
  for (const TimingSettingInfo& s : kTimingSettings) j[std::string(s.key)] = this->*s.field;
  return j;
}

nlohmann::json TimingOptions::ConfigJson() const {
  nlohmann::json roi = nlohmann::json::object();
  for (RoiKind k : kRoiKinds) {
    if (const auto& r = region(k)) roi[ToString(k)] = {r->x, r->y, r->width, r->height};
  }
  nlohmann::json j = {{"roi", roi}, {"capture_fps", capture_fps}};
  for (const TimingSettingInfo& s : kTimingSettings) j[std::string(s.key)] = this->*s.field;
  return j;
}

namespace {

nlohmann::json RoiJson(const std::optional<Roi>& r, bool given) {
  if (!r) return nullptr;
  return {{"x", r->x},
          {"y", r->y},
          {"w", r->width},
          {"h", r->height},
          {"source", given ? "given" : "auto"}};
}

}  // namespace

nlohmann::json ToJson(const VideoTiming& v) {
  nlohmann::json events = nlohmann::json::object(), reasons = nlohmann::json::object(),
                 corrections = nlohmann::json::object();
  for (EventKind k : kEventKinds) {
    const EventResult& r = v.at(k);
    if (r.correction) {
      corrections[ToString(k)] = {{"detected_time_s", OptionalJson(r.correction->detected_time_s)},
                                  {"who", r.correction->who},
                                  {"why", r.correction->why}};
    }
    if (!r.event) {
      events[ToString(k)] = nullptr;
      reasons[ToString(k)] = r.reason;
      continue;
    }
    const Event& e = *r.event;
    nlohmann::json j = {{"frame", e.frame},
                        {"time_s", e.time_s},
                        {"time_lo_s", e.time_lo_s},
                        {"time_hi_s", e.time_hi_s},
                        {"score", e.score},
                        {"pts_estimated", e.pts_estimated},
                        {"refined_time_s", OptionalJson(e.refined_time_s)}};
    if (e.refined_time_s) j["refined_method"] = e.refined_method;
    events[ToString(k)] = j;
  }
  nlohmann::json rois = nlohmann::json::object();
  for (RoiKind k : kRoiKinds) {
    rois[ToString(k)] = RoiJson(v.rois[static_cast<int>(k)], v.roi_given[static_cast<int>(k)]);
  }
  nlohmann::json j = {{"path", v.path},
                      {"width", v.info.width},
                      {"height", v.info.height},
                      {"codec", v.info.codec},
                      {"fps_nominal", v.info.fps_nominal},
                      {"time_source", v.info.time_source},
                      {"start_time_s", v.info.start_time_s},
                      {"vfr", v.vfr},
                      {"frames", v.frames},
                      {"container_frames", v.info.container_frames},
                      {"median_frame_interval_s", v.median_frame_interval_s},
                      {"max_frame_gap_s", v.max_frame_gap_s},
                      {"pts_unknown_frames", v.pts_unknown_frames},
                      {"decode_errors", v.decode_errors},
                      {"time_scale", v.time_scale},
                      {"rois", rois},
                      {"events", events},
                      {"reasons", reasons},
                      {"corrections", corrections},
                      {"pierce_time_s", OptionalJson(v.pierce_time_s)},
                      {"cut_time_s", OptionalJson(v.cut_time_s)},
                      {"exit_rise_at_laser_on", OptionalJson(v.exit_rise_at_laser_on)},
                      {"warnings", v.warnings}};
  if (v.trial) {  // only for split recordings: single videos keep their schema
    j["trial"] = {{"index", v.trial->index},
                  {"first_frame", v.trial->first_frame},
                  {"frames", v.trial->frames},
                  {"start_s", v.trial->start_s},
                  {"end_s", v.trial->end_s}};
  }
  return j;
}

VideoTiming VideoTimingFromJson(const nlohmann::json& j) {
  VideoTiming v;
  v.path = j.at("path").get<std::string>();
  v.info.path = v.path;
  v.info.width = j.at("width").get<int>();
  v.info.height = j.at("height").get<int>();
  v.info.codec = j.at("codec").get<std::string>();
  v.info.fps_nominal = j.at("fps_nominal").get<double>();
  v.info.time_source = j.at("time_source").get<std::string>();
  v.info.start_time_s =
      j.value("start_time_s", 0.0);  // documents of earlier versions counted from 0 too
  v.info.container_frames = j.at("container_frames").get<int64_t>();
  v.vfr = j.at("vfr").get<bool>();
  v.frames = j.at("frames").get<int64_t>();
  v.median_frame_interval_s = j.at("median_frame_interval_s").get<double>();
  v.max_frame_gap_s = j.at("max_frame_gap_s").get<double>();
  v.pts_unknown_frames = j.at("pts_unknown_frames").get<int64_t>();
  v.decode_errors = j.at("decode_errors").get<int64_t>();
  v.time_scale = j.at("time_scale").get<double>();
  for (RoiKind k : kRoiKinds) {
    const auto& r = j.at("rois").at(ToString(k));
    if (r.is_null()) continue;
    v.rois[static_cast<int>(k)] =
        Roi{r.at("x").get<int>(), r.at("y").get<int>(), r.at("w").get<int>(), r.at("h").get<int>()};
    v.roi_given[static_cast<int>(k)] = r.at("source").get<std::string>() == "given";
  }
  for (EventKind k : kEventKinds) {
    EventResult& r = v.events[static_cast<int>(k)];
    if (j.at("corrections").contains(ToString(k))) {
      const auto& c = j.at("corrections").at(ToString(k));
      r.correction =
          ManualCorrection{OptionalFromJson(c, "detected_time_s"), c.at("who").get<std::string>(),
                           c.at("why").get<std::string>()};
    }
    const auto& e = j.at("events").at(ToString(k));
    if (e.is_null()) {
      r.reason = j.at("reasons").at(ToString(k)).get<std::string>();
      continue;
    }
    Event ev;
    ev.frame = e.at("frame").get<int64_t>();
    ev.time_s = e.at("time_s").get<double>();
    ev.time_lo_s = e.at("time_lo_s").get<double>();
    ev.time_hi_s = e.at("time_hi_s").get<double>();
    ev.score = e.at("score").get<double>();
    ev.pts_estimated = e.at("pts_estimated").get<bool>();
    ev.refined_time_s = OptionalFromJson(e, "refined_time_s");
    if (ev.refined_time_s) ev.refined_method = e.at("refined_method").get<std::string>();
    r.event = ev;
  }
  v.pierce_time_s = OptionalFromJson(j, "pierce_time_s");
  v.cut_time_s = OptionalFromJson(j, "cut_time_s");
  v.exit_rise_at_laser_on = OptionalFromJson(j, "exit_rise_at_laser_on");
  v.warnings = j.at("warnings").get<std::vector<std::string>>();
  if (j.contains("trial")) {
    const auto& t = j.at("trial");
    v.trial = TrialSpan{t.at("index").get<int>(), t.at("first_frame").get<int64_t>(),
                        t.at("frames").get<int64_t>(), t.at("start_s").get<double>(),
                        t.at("end_s").get<double>()};
  }
  return v;
}

}  // namespace stemcut::video
