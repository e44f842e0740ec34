#include "stemcut/video/checks.h"

#include <fmt/format.h>

#include <algorithm>

namespace stemcut::video {
namespace {

constexpr size_t kMinVideosForScore = 3;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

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
      if (const auto& e = t->at(k).event) scores.push_back(e->score);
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
      if (!e || !median || !(*median > 0.0) || e->score >= weak * *median) continue;
      weak_events += fmt::format("{}{} at {:.4g} s scores {:.3g}, {:.2g} of the median {:.3g}",
                                 weak_events.empty() ? "" : "; ", ToString(k), e->time_s, e->score,
                                 e->score / *median, *median);
    }
    if (!weak_events.empty()) {
      flags.push_back({DataCheck::kWeakEvent, t->path,
                       weak_events + fmt::format(" (over {} videos)", timings.size())});
    }
    const auto on = TimeOf(*t, EventKind::kLaserOn);
    const auto pierce = TimeOf(*t, EventKind::kPierce);
    const auto detach = TimeOf(*t, EventKind::kDetach);
    auto order = [&](const char* what) {
      flags.push_back({DataCheck::kEventOrder, t->path, what});
    };
    if (on && pierce && *pierce <= *on) {
      order(fmt::format("pierce at {:.4g} s is not after laser_on at {:.4g} s", *pierce, *on).c_str());
    }
    if (on && detach && *detach <= *on) {
      order(fmt::format("detach at {:.4g} s is not after laser_on at {:.4g} s", *detach, *on).c_str());
    }
    if (pierce && detach && *detach < *pierce) {
      order(fmt::format("detach at {:.4g} s comes before pierce at {:.4g} s", *detach, *pierce).c_str());
    }
  }
  return flags;
}

}  // namespace stemcut::video
