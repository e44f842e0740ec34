#include "stemcut/video/corrections.h"

#include <fmt/format.h>

#include <cmath>
#include <set>

#include "stemcut/core/csv.h"
#include "stemcut/core/number.h"

namespace stemcut::video {

std::vector<EventCorrection> ReadCorrections(const std::string& path) {
  const CsvTable csv = ReadCsvFile(path);
  const char* why_columns = "a corrections table (video, event, time_s, who, why)";
  const int video = csv.Require("video", why_columns), event = csv.Require("event", why_columns),
            time = csv.Require("time_s", why_columns), who = csv.Require("who", why_columns),
            why = csv.Require("why", why_columns);
  std::vector<EventCorrection> out;
  std::set<std::pair<std::string, int>> seen;
  for (const CsvRow& row : csv.rows) {
    EventCorrection c;
    c.where = csv.Where(row, video);  // the row, for messages about the whole correction
    c.video = row.fields[video];
    if (c.video.empty())
      throw InputError(csv.Where(row, video), "expected the video the correction is for");
    if (!FromString(row.fields[event], &c.event)) {
      throw InputError(csv.Where(row, event),
                       "expected an event (laser_on, pierce, detach or laser_off), got '" +
                           row.fields[event] + "'");
    }
    const std::string& t = row.fields[time];
    if (t != "none") {
      const NumberParse parsed = ParseNumber(t);
      if (parsed.status != NumberStatus::kOk || parsed.number.value < 0.0) {
        throw InputError(
            csv.Where(row, time),
            "expected the event's time in seconds (a number ≥ 0) or none, got '" + t + "'");
      }
      c.time_s = parsed.number.value;
    }
    c.who = row.fields[who];
    c.why = row.fields[why];
    if (c.who.empty()) throw InputError(csv.Where(row, who), "expected who made the correction");
    if (c.why.empty()) throw InputError(csv.Where(row, why), "expected why the event is corrected");
    if (!seen.insert({c.video, static_cast<int>(c.event)}).second) {
      throw InputError(c.where,
                       fmt::format("{} of {} is corrected twice", ToString(c.event), c.video));
    }
    out.push_back(std::move(c));
  }
  return out;
}

void ApplyCorrections(const std::vector<EventCorrection>& corrections, const std::string& name,
                      VideoTiming* timing) {
  bool changed = false;
  for (const EventCorrection& c : corrections) {
    if (c.video != name) continue;
    EventResult& r = timing->events[static_cast<int>(c.event)];
    ManualCorrection m;
    if (r.event) m.detected_time_s = r.event->refined_time_s.value_or(r.event->time_s);
    m.who = c.who;
    m.why = c.why;
    if (!c.time_s) {
      r.event.reset();
      r.reason = "removed by hand (" + c.who + "): " + c.why;
    } else {
      const double interval =
          timing->median_frame_interval_s > 0.0 ? timing->median_frame_interval_s : 0.0;
      // A trial of a split recording spans [start_s, end_s] of the
      // recording's clock; a video starts at 0.
      const double start_s = timing->trial ? timing->trial->start_s : 0.0;
      const double end_s = timing->trial ? timing->trial->end_s + interval
                                         : interval * static_cast<double>(timing->frames);
      if (*c.time_s > end_s) {
        throw InputError(c.where, fmt::format("{} set to {:g} s, after the end of {} ({:.4g} s)",
                                              ToString(c.event), *c.time_s, name, end_s));
      }
      if (*c.time_s < start_s) {
        throw InputError(c.where, fmt::format("{} set to {:g} s, before the start of {} ({:.4g} s)",
                                              ToString(c.event), *c.time_s, name, start_s));
      }
      Event e;
      // The frame that shows it: the first at or after the time, on the
      // median interval (frame times are not kept with a timing).
      const int64_t first = FirstFrame(*timing);
      e.frame = first +
                (interval > 0.0
                     ? std::min<int64_t>(
                           timing->frames - 1,
                           static_cast<int64_t>(std::ceil((*c.time_s - start_s) / interval - 1e-9)))
                     : 0);
      e.time_s = e.time_lo_s = e.time_hi_s = *c.time_s;
      e.score = 0.0;
      r.event = e;
      r.reason.clear();
    }
    r.correction = m;
    changed = true;
  }
  if (changed) UpdateDurations(timing);
}

}  // namespace stemcut::video
