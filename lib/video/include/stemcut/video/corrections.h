// Corrections by hand, on the record: an engineer who has looked at the
// frames sets an event's time, or says the event did not happen, and signs
// it with who and why. Corrections are read from a CSV
//
//   video,event,time_s,who,why
//   videos/t18.mp4,pierce,2.000,AB,"exit region in the smoke; frames 118-121"
//   videos/t21.mp4,detach,none,AB,"the fruit swung, it did not fall"
//
// (video paths as the study names them; time_s in the video's own time, or
// `none`) and applied after the detection: the corrected event keeps the
// detected time beside the new one, and pierce and cut times follow the
// corrected events. Every output marks a corrected event, and the report
// lists each correction.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "stemcut/core/error.h"
#include "stemcut/video/timing.h"

namespace stemcut::video {

struct EventCorrection {
  std::string video;  // as the CSV names it
  EventKind event = EventKind::kPierce;
  std::optional<double> time_s;  // none: the event did not happen
  std::string who;
  std::string why;
  SourceLocation where;  // the CSV row, for messages
};

// Reads a corrections CSV. Throws InputError naming the file, line and
// column for a missing column, an unknown event, a time that is not a
// non-negative number or `none`, an empty who or why, or the same event of
// one video corrected twice.
std::vector<EventCorrection> ReadCorrections(const std::string& path);

// Applies the corrections of `timing`'s video (those whose `video` equals
// `name`) to it. Throws InputError naming the correction's row when a time
// lies outside the video.
void ApplyCorrections(const std::vector<EventCorrection>& corrections, const std::string& name,
                      VideoTiming* timing);

}  // namespace stemcut::video
