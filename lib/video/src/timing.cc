// The public entry points of event timing (timing.h); the detector itself is
// in cell_grid.cc, regions.cc and events.cc (detector.h), the options and the
// JSON in timing_json.cc.
#include "stemcut/video/timing.h"

#include <charconv>
#include <filesystem>
#include <string>

#include "detector.h"
#include "stemcut/core/error.h"

namespace stemcut::video {

std::string TimingName(const VideoTiming& timing) {
  return timing.trial ? timing.path + "#" + std::to_string(timing.trial->index) : timing.path;
}

std::string TimingFileStem(const VideoTiming& timing) {
  return std::filesystem::path(timing.path).stem().string() +
         (timing.trial ? ".trial" + std::to_string(timing.trial->index) : std::string());
}

bool ParseTrialName(const std::string& name, std::string* path, int* index) {
  const size_t hash = name.rfind('#');
  if (hash == std::string::npos || hash + 1 == name.size()) return false;
  const char* first = name.data() + hash + 1;
  const char* last = name.data() + name.size();
  const auto [end, ec] = std::from_chars(first, last, *index);
  if (ec != std::errc() || end != last || *first == '-' || *first == '+') return false;
  *path = name.substr(0, hash);
  return true;
}

void UpdateDurations(VideoTiming* timing) {
  const auto& on = timing->at(EventKind::kLaserOn).event;
  const auto& pierce = timing->at(EventKind::kPierce).event;
  const auto& detach = timing->at(EventKind::kDetach).event;
  timing->pierce_time_s.reset();
  timing->cut_time_s.reset();
  if (on && pierce) timing->pierce_time_s = pierce->time_s - on->time_s;
  if (on && detach)
    timing->cut_time_s = detach->refined_time_s.value_or(detach->time_s) - on->time_s;
}

VideoTiming DetectEvents(const VideoFeatures& features, const TimingOptions& options) {
  std::string error;
  if (!options.Validate(&error)) throw InputError(error);
  return detail::Detector(features, options).Run();
}

VideoTiming TimeVideo(const std::string& path, const TimingOptions& options,
                      const FeatureOptions& feature_options) {
  std::string error;
  if (!options.Validate(&error)) throw InputError(error);
  return DetectEvents(ExtractFeatures(path, feature_options), options);
}

}  // namespace stemcut::video
