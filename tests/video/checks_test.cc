// The per-video data checks on rendered trials: an exit region placed over
// the glow's edge (it lights with the laser, not with the pierce) is flagged
// while the automatic one is not, and a pierce one or two frames after
// laser_on is flagged as a duration the video does not resolve.
#include "stemcut/video/checks.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "stemcut/synth/trial_video.h"
#include "stemcut/video/features.h"
#include "stemcut/video/timing.h"
#include "test_util.h"

namespace stemcut::video {
namespace {

using stemcut::testing::ScratchDir;
using ::testing::HasSubstr;

std::vector<DataFlag> FlagsOf(const VideoTiming& t, DataCheck check) {
  std::vector<DataFlag> out;
  for (const DataFlag& f : CheckTimings({&t})) {
    if (f.check == check) out.push_back(f);
  }
  return out;
}

TEST(VideoChecks, AnExitRegionThatLightsWithTheLaserIsFlagged) {
  const std::string path = (ScratchDir("video_checks") / "pierce.mp4").string();
  synth::TrialVideoOptions v;
  v.pierce_time_s = 0.9;
  synth::WriteTrialVideo(path, v);
  const VideoFeatures features = ExtractFeatures(path);
  const VideoTiming automatic = DetectEvents(features, {});
  const auto& spot = automatic.rois[static_cast<int>(RoiKind::kSpot)];
  const auto& exit = automatic.rois[static_cast<int>(RoiKind::kExit)];
  ASSERT_TRUE(spot && exit && automatic.exit_rise_at_laser_on);
  EXPECT_LT(*automatic.exit_rise_at_laser_on, 0.1);
  EXPECT_TRUE(FlagsOf(automatic, DataCheck::kExitLitAtLaserOn).empty());

  // Widen the exit region leftwards, into the glow's edge, until the pierce
  // is still found but the region already lit with the laser.
  const int right = exit->x + exit->width;
  int flagged = 0, regions = 0;
  for (int left = spot->x + spot->width - 8; left < exit->x; ++left) {
    TimingOptions o;
    o.exit = Roi{left, exit->y, right - left, exit->height};
    const VideoTiming t = DetectEvents(features, o);
    if (!t.exit_rise_at_laser_on) continue;  // the glow hides the pierce: no event at all
    ++regions;
    const bool lit = *t.exit_rise_at_laser_on >= InfoOf(DataCheck::kExitLitAtLaserOn).threshold;
    const auto flags = FlagsOf(t, DataCheck::kExitLitAtLaserOn);
    EXPECT_EQ(flags.size(), lit ? 1u : 0u) << left;
    if (!lit) continue;
    ++flagged;
    EXPECT_THAT(flags[0].Text(),
                HasSubstr("exit_lit_at_laser_on: video " + path + ": the exit region (given)"));
  }
  EXPECT_GE(regions, 3);
  EXPECT_GE(flagged, 1);  // the region nearest the glow that still shows a pierce
  // The value survives the JSON round trip the cache and `stemcut run` use.
  TimingOptions o;
  o.exit = Roi{spot->x + spot->width, exit->y, right - spot->x - spot->width, exit->height};
  const VideoTiming t = DetectEvents(features, o);
  const VideoTiming back = VideoTimingFromJson(ToJson(t));
  EXPECT_EQ(back.exit_rise_at_laser_on, t.exit_rise_at_laser_on);
}

TEST(VideoChecks, APierceTooSoonAfterLaserOnToResolveIsFlagged) {
  const std::filesystem::path dir = ScratchDir("video_checks_short");
  for (const double frames : {1.5, 6.0}) {
    synth::TrialVideoOptions v;
    v.fps = 30.0;
    v.pierce_time_s = frames / v.fps;
    const std::string path =
        (dir / ("pierce_" + std::to_string(static_cast<int>(frames)) + ".mp4")).string();
    synth::WriteTrialVideo(path, v);
    const VideoTiming t = TimeVideo(path, {});
    const auto& on = t.at(EventKind::kLaserOn).event;
    const auto& pierce = t.at(EventKind::kPierce).event;
    ASSERT_TRUE(on && pierce) << path;
    const auto flags = FlagsOf(t, DataCheck::kShortDuration);
    if (frames < 3) {
      ASSERT_EQ(flags.size(), 1u) << path;
      EXPECT_THAT(flags[0].detail,
                  HasSubstr("pierce " + std::to_string(pierce->frame - on->frame) + " frame"));
    } else {
      EXPECT_TRUE(flags.empty()) << flags[0].Text();
    }
  }
}

}  // namespace
}  // namespace stemcut::video
