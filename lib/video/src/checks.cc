#include "stemcut/video/checks.h"

#include <fmt/format.h>

#include <algorithm>

#include "stemcut/stats/order.h"

namespace stemcut::video {
namespace {

constexpr size_t kMinVideosForScore = 3;

using stats::Median;

std::optional<double> TimeOf(const VideoTiming& t, EventKind k) {
  const auto& e = t.at(k).event;
  if (!e) return std::nullopt;
  return e->time_s;
}

}  // namespace

std::vector<DataFlag> CheckTimings(const std::vector<const VideoTiming*>& timings) {
  // The median score of each event over the videos that show it.
  std::array<std::optional<double>, kEventKinds.size()> median_score;
  for (EventKind k : kEventKinds) {
    std::vector<double> scores;
    for (const VideoTiming* t : timings) {
      // An event set by hand has no detection score; a person vouches for it.
      if (const auto& e = t->at(k).event; e && !t->at(k).correction) scores.push_back(e->score);
    }
    if (scores.size() >= kMinVideosForScore) median_score[static_cast<int>(k)] = Median(scores);
  }
  const double weak = InfoOf(DataCheck::kWeakEvent).threshold;
  std::vector<DataFlag> flags;
  for (const VideoTiming* t : timings) {
    std::string weak_events;  // one flag per video, naming each weak event
    for (EventKind k : kEventKinds) {
      const auto& e = t->at(k).event;
      const auto& median = median_score[static_cast<int>(k)];
      if (!e || t->at(k).correction || !median || !(*median > 0.0) || e->score >= weak * *median)
        continue;
      weak_events += fmt::format("{}{} at {:.4g} s scores {:.3g}, {:.2g} of the median {:.3g}",
                                 weak_events.empty() ? "" : "; ", ToString(k), e->time_s, e->score,
                                 e->score / *median, *median);
    }
    if (!weak_events.empty()) {
      flags.push_back({DataCheck::kWeakEvent, TimingName(*t),
                       weak_events + fmt::format(" (over {} videos)", timings.size())});
    }
    const auto on = TimeOf(*t, EventKind::kLaserOn);
    const auto pierce = TimeOf(*t, EventKind::kPierce);
    const auto detach = TimeOf(*t, EventKind::kDetach);
    auto order = [&](const char* what) {
      flags.push_back({DataCheck::kEventOrder, TimingName(*t), what});
    };
    if (on && pierce && *pierce <= *on) {
      order(fmt::format("pierce at {:.4g} s is not after laser_on at {:.4g} s", *pierce, *on)
                .c_str());
    }
    if (on && detach && *detach <= *on) {
      order(fmt::format("detach at {:.4g} s is not after laser_on at {:.4g} s", *detach, *on)
                .c_str());
    }
    if (pierce && detach && *detach < *pierce) {
      order(fmt::format("detach at {:.4g} s comes before pierce at {:.4g} s", *detach, *pierce)
                .c_str());
    }
    const double lit = InfoOf(DataCheck::kExitLitAtLaserOn).threshold;
    if (t->exit_rise_at_laser_on && *t->exit_rise_at_laser_on >= lit &&
        !t->at(EventKind::kPierce).correction) {
      flags.push_back(
          {DataCheck::kExitLitAtLaserOn, TimingName(*t),
           fmt::format(
               "the exit region{} rose by {:.2g} of the pierce's step within 50 ms of laser_on",
               t->roi_given[static_cast<int>(RoiKind::kExit)] ? " (given)" : " (automatic)",
               *t->exit_rise_at_laser_on)});
    }
    // Durations in frames: a pierce two frames after laser_on is a time of
    // +-50%, whatever the frame rate.
    const auto& on_event = t->at(EventKind::kLaserOn).event;
    const double min_frames = InfoOf(DataCheck::kShortDuration).threshold;
    std::string short_events;
    for (EventKind k : {EventKind::kPierce, EventKind::kDetach}) {
      const auto& e = t->at(k).event;
      if (!on_event || !e || e->frame <= on_event->frame) continue;  // event_order's case
      const int64_t frames = e->frame - on_event->frame;
      if (static_cast<double>(frames) >= min_frames) continue;
      short_events +=
          fmt::format("{}{} {} frame{} after laser_on ({:.4g} s)", short_events.empty() ? "" : "; ",
                      ToString(k), frames, frames == 1 ? "" : "s", e->time_s - on_event->time_s);
    }
    if (!short_events.empty())
      flags.push_back({DataCheck::kShortDuration, TimingName(*t), short_events});
  }
  return flags;
}

}  // namespace stemcut::video
