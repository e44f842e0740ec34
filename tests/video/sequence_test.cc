// Image sequences from high-speed cameras: numbered PNG frames rendered by
// the synthetic generator (lossless, so the frames are exactly the scene),
// timed from the capture rate or from a timestamps file, against the
// generator's truth; and every way a sequence can be malformed.
#include "stemcut/video/sequence.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "stemcut/core/atomic_file.h"
#include "stemcut/synth/trial_video.h"
#include "stemcut/video/accuracy.h"
#include "stemcut/video/batch.h"
#include "test_util.h"

namespace stemcut::video {
namespace {

namespace fs = std::filesystem;
using stemcut::testing::InputErrorMessage;
using stemcut::testing::ScratchDir;
using stemcut::testing::WriteText;
using ::testing::HasSubstr;

// Renders a sequence into dir/<name>/f_%05d.png and returns its directory.
std::string Render(const fs::path& dir, const std::string& name, synth::TrialVideoOptions v,
                   VideoTruth* truth) {
  const std::string pattern = (dir / name / "f_%05d.png").string();
  *truth = synth::WriteTrialVideo(pattern, v);
  return (dir / name).string();
}

void ExpectWithinOneFrame(const VideoTiming& t, const VideoTruth& truth) {
  const AccuracyReport report = MeasureAccuracy({t}, {truth});
  for (const EventAccuracy& e : report.events) {
    SCOPED_TRACE(ToString(e.kind));
    EXPECT_EQ(e.detected, e.truths);
    EXPECT_EQ(e.within_one, e.truths) << "worst " << e.worst_units;
    EXPECT_EQ(e.false_positives, 0);
  }
}

TEST(ImageSequence, A1000FpsPngSequenceIsTimedFromItsFrameRate) {
  const fs::path dir = ScratchDir("sequence_1000");
  const synth::TrialVideoOptions v{.fps = 1000.0,
                                   .duration_s = 0.6,
                                   .laser_on_s = 0.15,
                                   .pierce_time_s = 0.25,
                                   .max_on_time_s = 0.4};
  VideoTruth truth;
  const std::string frames = Render(dir, "run1", v, &truth);
  EXPECT_FALSE(fs::exists(frames + "/timestamps.csv"));  // constant rate: the rate alone
  FeatureOptions features;
  features.sequence_fps = 1000.0;
  const VideoTiming t = TimeVideo(frames, {}, features);
  EXPECT_EQ(t.info.time_source, "frame rate");
  EXPECT_EQ(t.frames, 600);
  EXPECT_EQ(t.info.codec, "png");
  EXPECT_NEAR(t.median_frame_interval_s, 1e-3, 1e-12);
  ExpectWithinOneFrame(t, truth);
  ASSERT_TRUE(t.pierce_time_s);
  EXPECT_NEAR(*t.pierce_time_s, 0.25, 1.5e-3);
  // The same frames named by their pattern give the same times.
  const VideoTiming by_pattern = TimeVideo(frames + "/f_%05d.png", {}, features);
  EXPECT_EQ(by_pattern.pierce_time_s, t.pierce_time_s);
  EXPECT_EQ(TruthPathFor(frames), frames + "/truth.json");
  // Without a rate there is no time to give.
  EXPECT_THAT(
      InputErrorMessage([&] { TimeVideo(frames, {}, {}); }),
      HasSubstr("an image sequence holds no times: give its capture rate (--frame-rate FPS)"));
}

TEST(ImageSequence, ATimestampsFileGivesEachFrameItsTimeAndWinsOverTheRate) {
  const fs::path dir = ScratchDir("sequence_vfr");
  // Jittered intervals and dropped frames: only the file knows the times.
  const synth::TrialVideoOptions v{.fps = 240.0,
                                   .duration_s = 1.0,
                                   .vfr = true,
                                   .pierce_time_s = std::nullopt,
                                   .cut_time_s = 0.4};
  VideoTruth truth;
  const std::string frames = Render(dir, "cut", v, &truth);
  ASSERT_TRUE(fs::exists(frames + "/timestamps.csv"));
  FeatureOptions features;
  features.sequence_fps = 240.0;  // ignored: the file wins
  const VideoTiming t = TimeVideo(frames, {}, features);
  EXPECT_EQ(t.info.time_source, "timestamps file");
  EXPECT_TRUE(t.vfr);
  EXPECT_GT(t.max_frame_gap_s, 1.5 * t.median_frame_interval_s);  // a dropped frame
  ExpectWithinOneFrame(t, truth);
  // Through the batch: the cache notices a changed frame.
  BatchOptions batch;
  batch.features = features;
  batch.cache_dir = (dir / "cache").string();
  ASSERT_TRUE(TimeVideos({frames}, batch)[0].timing);
  EXPECT_TRUE(TimeVideos({frames}, batch)[0].from_cache);
  fs::copy_file(frames + "/f_00002.png", frames + "/f_00001.png",
                fs::copy_options::overwrite_existing);
  EXPECT_FALSE(TimeVideos({frames}, batch)[0].from_cache);
}

TEST(ImageSequence, MalformedSequencesAreRefusedWithTheReason) {
  const fs::path dir = ScratchDir("sequence_bad");
  const synth::TrialVideoOptions v{
      .fps = 100.0, .duration_s = 0.3, .laser_on_s = 0.1, .pierce_time_s = 0.1};
  VideoTruth truth;
  const std::string frames = Render(dir, "ok", v, &truth);
  FeatureOptions features;
  features.sequence_fps = 100.0;
  auto copy = [&](const std::string& name) {
    const fs::path to = dir / name;
    fs::remove_all(to);
    fs::copy(frames, to);
    return to.string();
  };
  const std::string gap = copy("gap");
  fs::remove(gap + "/f_00007.png");
  EXPECT_THAT(InputErrorMessage([&] { FindImageSequence(gap); }),
              HasSubstr("frame 7 is missing: the sequence jumps from " + gap + "/f_00006.png to " +
                        gap + "/f_00008.png"));
  const std::string mixed = copy("mixed");
  fs::copy_file(mixed + "/f_00001.png", mixed + "/f_00031.tif");
  EXPECT_THAT(InputErrorMessage([&] { FindImageSequence(mixed); }),
              HasSubstr("mixes image types (.png, .tif)"));
  const std::string two = copy("two");
  fs::copy_file(two + "/f_00001.png", two + "/g_00001.png");
  EXPECT_THAT(InputErrorMessage([&] { FindImageSequence(two); }),
              HasSubstr("named in 2 different ways"));
  // A pattern picks one of them out.
  EXPECT_EQ(FindImageSequence(two + "/f_%05d.png").files.size(), 30u);
  const fs::path empty = dir / "empty";
  fs::create_directories(empty);
  EXPECT_THAT(InputErrorMessage([&] { FindImageSequence(empty.string()); }),
              HasSubstr("is a directory with no images in it"));
  EXPECT_THAT(InputErrorMessage([&] { FindImageSequence(frames + "/x_%03d.png"); }),
              HasSubstr("no frames match the pattern"));
  // Timestamps: one per frame, increasing, numbers.
  const std::string few = copy("few");
  WriteText(fs::path(few) / "timestamps.csv", "time_s\n0\n0.01\n0.02\n");
  EXPECT_THAT(InputErrorMessage([&] { TimeVideo(few, {}, features); }),
              HasSubstr(few + "/timestamps.csv: 3 times for a sequence of more frames"));
  const std::string back = copy("back");
  WriteText(fs::path(back) / "timestamps.csv", "frame,time_s\n1,0.00\n2,0.01\n3,0.005\n");
  EXPECT_THAT(InputErrorMessage([&] { ReadFrameTimestamps(back + "/timestamps.csv"); }),
              HasSubstr("timestamps.csv:4: times must increase: 0.005 s does not follow 0.01 s"));
  WriteText(fs::path(back) / "timestamps.csv", "0\n0.01\nabc\n");
  EXPECT_THAT(InputErrorMessage([&] { ReadFrameTimestamps(back + "/timestamps.csv"); }),
              HasSubstr("timestamps.csv:3: expected a time in seconds, got 'abc'"));
  // A CSV with a frame column and absolute camera times is read relative.
  WriteText(fs::path(back) / "timestamps.csv", "frame,time_s\n1,100.5\n2,100.51\n");
  EXPECT_EQ(ReadFrameTimestamps(back + "/timestamps.csv"),
            (std::vector<double>{0.0, 100.51 - 100.5}));
}

}  // namespace
}  // namespace stemcut::video
