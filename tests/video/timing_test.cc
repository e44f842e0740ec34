// Event timing on synthetic trial videos with known truth: the accuracy suite,
// given regions, slow-motion scaling, the cache, shards and their merge, bad
// input in a batch, review files and the timing config file.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <set>

#include "stemcut/core/atomic_file.h"
#include "stemcut/synth/trial_video.h"
#include "stemcut/video/accuracy.h"
#include "stemcut/video/batch.h"
#include "stemcut/video/review.h"
#include "stemcut/video/timing_config.h"
#include "test_util.h"

namespace stemcut::video {
namespace {

using stemcut::testing::InputErrorMessage;
using stemcut::testing::ScratchDir;
using stemcut::testing::WriteText;

// The standard suite. CTest runs every test in its own process, so each
// process writes, into its own directory, only the videos its test uses.
class SuiteTest : public ::testing::Test {
 protected:
  static const std::filesystem::path& Dir() {
    static const std::filesystem::path dir =
        ScratchDir("timing_suite_" + std::to_string(::getpid()));
    return dir;
  }
  // Writes the suite entry `name` (once) and returns its path.
  static std::string Find(const std::string& name, VideoTruth* truth = nullptr) {
    for (const auto& entry : synth::StandardSuite(1)) {
      if (entry.name != name) continue;
      const std::string path = (Dir() / entry.name).string();
      const VideoTruth t = synth::WriteTrialVideo(path, entry.options);
      if (truth) *truth = t;
      return path;
    }
    ADD_FAILURE() << "no suite video " << name;
    return "";
  }
  static void WriteAll(std::vector<std::string>* paths, std::vector<VideoTruth>* truths) {
    for (const auto& entry : synth::StandardSuite(1)) {
      truths->emplace_back();
      paths->push_back(Find(entry.name, &truths->back()));
    }
  }
};

TEST_F(SuiteTest, AccuracyMeetsTheTargetsOnEveryEventType) {
  std::vector<std::string> paths;
  std::vector<VideoTruth> truths;
  WriteAll(&paths, &truths);
  ASSERT_GE(paths.size(), 20u);
  BatchOptions options;
  options.jobs = 2;
  const auto outcomes = TimeVideos(paths, options);
  std::vector<VideoTiming> timings;
  for (const auto& o : outcomes) {
    ASSERT_TRUE(o.timing) << o.error;
    timings.push_back(*o.timing);
  }
  const AccuracyReport report = MeasureAccuracy(timings, truths);
  for (const EventAccuracy& e : report.events) {
    SCOPED_TRACE(ToString(e.kind));
    EXPECT_GT(e.truths, 0);
    EXPECT_EQ(e.detected, e.truths);
    EXPECT_GE(e.within_one, 0.95 * e.truths);
    EXPECT_EQ(e.beyond_two, 0) << "worst " << e.worst_units << " in " << e.worst_video;
    EXPECT_EQ(e.false_positives, 0);
  }
  EXPECT_TRUE(report.Passes());
  // The suite covers the cases the issue lists.
  int vfr = 0, mjpeg = 0, cut = 0, no_pierce = 0;
  for (const auto& t : truths) {
    vfr += t.vfr;
    mjpeg += t.codec == "mjpeg";
    cut += t.detach_s.has_value();
    no_pierce += !t.pierce_s.has_value();
  }
  EXPECT_GT(vfr, 0);
  EXPECT_GT(mjpeg, 0);
  EXPECT_GT(cut, 0);
  EXPECT_GT(no_pierce, 0);
}

TEST_F(SuiteTest, AbsentEventsAreNullWithAReason) {
  const VideoTiming t = TimeVideo(Find("30cfr_h264_nopierce.mp4"), {});
  EXPECT_TRUE(t.at(EventKind::kLaserOn).event);
  EXPECT_FALSE(t.at(EventKind::kPierce).event);
  EXPECT_FALSE(t.at(EventKind::kDetach).event);
  EXPECT_FALSE(t.at(EventKind::kPierce).reason.empty());
  EXPECT_FALSE(t.at(EventKind::kDetach).reason.empty());
  EXPECT_FALSE(t.pierce_time_s);
  EXPECT_FALSE(t.cut_time_s);
}

TEST_F(SuiteTest, CutTimeUsesTheBallisticReleaseAndPierceTimeIsADifferenceOfTimestamps) {
  const VideoTiming t = TimeVideo(Find("240cfr_h264_cut.mp4"), {});
  const auto& detach = t.at(EventKind::kDetach).event;
  ASSERT_TRUE(detach);
  EXPECT_EQ(detach->refined_method, "ballistic_fit");
  EXPECT_LT(*detach->refined_time_s, detach->time_s);
  const auto& on = t.at(EventKind::kLaserOn).event;
  const auto& pierce = t.at(EventKind::kPierce).event;
  ASSERT_TRUE(on && pierce && t.cut_time_s && t.pierce_time_s);
  EXPECT_DOUBLE_EQ(*t.pierce_time_s, pierce->time_s - on->time_s);
  EXPECT_DOUBLE_EQ(*t.cut_time_s, *detach->refined_time_s - on->time_s);
  EXPECT_EQ(detach->time_hi_s, detach->time_s);
  EXPECT_LT(detach->time_lo_s, detach->time_hi_s);
}

TEST_F(SuiteTest, AGivenRoiWinsAndARoiOutsideTheFrameIsAnError) {
  const std::string path = Find("60cfr_h264_pierce.mp4");
  const VideoTiming automatic = TimeVideo(path, {});
  ASSERT_TRUE(automatic.rois[0]);
  TimingOptions o;
  o.spot = Roi{150, 66, 24, 24};
  const VideoTiming given = TimeVideo(path, o);
  EXPECT_TRUE(given.roi_given[0]);
  EXPECT_EQ(given.rois[0]->ToString(), "150,66,24,24");
  EXPECT_EQ(given.at(EventKind::kLaserOn).event->frame,
            automatic.at(EventKind::kLaserOn).event->frame);
  o.spot = Roi{370, 200, 40, 40};
  EXPECT_EQ(InputErrorMessage([&] { TimeVideo(path, o); }),
            path + ": ROI spot=370,200,40,40 lies outside the 384x216 frame");
}

TEST_F(SuiteTest, CaptureFpsScalesEveryTime) {
  const std::string path = Find("120cfr_h264_pierce.mp4");
  const VideoTiming stored = TimeVideo(path, {});
  TimingOptions o;
  o.capture_fps = 480;  // filmed at 480, stored at 120: real time is a quarter
  o.baseline_s = 0.05;  // the baseline is real time too
  const VideoTiming slow = TimeVideo(path, o);
  EXPECT_DOUBLE_EQ(slow.time_scale, 0.25);
  EXPECT_NEAR(*slow.pierce_time_s, 0.25 * *stored.pierce_time_s, 1e-12);
}

TEST_F(SuiteTest, CacheSkipsUnchangedVideosAndMissesOnChangedSettingsOrContent) {
  const auto cache = ScratchDir("timing_cache");
  BatchOptions o;
  o.cache_dir = cache.string();
  const std::vector<std::string> two = {Find("30cfr_h264_pierce.mp4"), Find("30cfr_h264_cut.mp4")};
  const auto first = TimeVideos(two, o);
  EXPECT_FALSE(first[0].from_cache);
  const auto second = TimeVideos(two, o);
  EXPECT_TRUE(second[0].from_cache);
  EXPECT_TRUE(second[1].from_cache);
  EXPECT_EQ(BatchJson(first, o), BatchJson(second, o));
  o.timing.on_min_rise = 45;  // other settings: other key
  EXPECT_FALSE(TimeVideos(two, o)[0].from_cache);
  // Same name, other content: the key is the content's hash.
  const auto copy_dir = ScratchDir("timing_cache_copy");
  const std::string renamed = (copy_dir / "a.mp4").string();
  std::filesystem::copy_file(two[0], renamed);
  BatchOptions d;
  d.cache_dir = cache.string();
  EXPECT_TRUE(TimeVideos({renamed}, d)[0].from_cache);  // same bytes under another name
  std::filesystem::copy_file(two[1], renamed, std::filesystem::copy_options::overwrite_existing);
  const auto changed = TimeVideos({renamed}, d);
  EXPECT_TRUE(changed[0].from_cache);  // its bytes are the cut video's, cached above
  EXPECT_TRUE(changed[0].timing->at(EventKind::kDetach).event);
  EXPECT_EQ(changed[0].timing->path, renamed);
}

TEST_F(SuiteTest, ShardsMergeIntoExactlyTheUnshardedDocument) {
  std::vector<std::string> some;
  for (const char* name : {"30cfr_h264_pierce.mp4", "30cfr_h264_cut.mp4", "30vfr_h264_pierce.mp4",
                           "30cfr_mjpeg_pierce.mkv", "60cfr_h264_pierce.mp4",
                           "30cfr_h264_nopierce.mp4", "30vfr_h264_cut.mp4"}) {
    some.push_back(Find(name));
  }
  BatchOptions whole;
  const nlohmann::json all = BatchJson(TimeVideos(some, whole), whole);
  std::vector<nlohmann::json> shards;
  std::vector<std::string> names;
  size_t videos = 0;
  for (int k = 1; k <= 3; ++k) {
    BatchOptions part;
    part.shard = Shard{k, 3};
    shards.push_back(BatchJson(TimeVideos(some, part), part));
    videos += shards.back().at("videos").size();
    names.push_back("shard" + std::to_string(k));
    EXPECT_EQ(shards.back().at("shard"), std::to_string(k) + "/3");
  }
  EXPECT_EQ(videos, some.size());
  const nlohmann::json merged = MergeBatchJson(shards, names);
  EXPECT_EQ(merged.at("shard"), all.at("shard"));  // null, as unsharded
  EXPECT_EQ(merged, all);
  // The same shard twice, or shards of other settings, are refused.
  EXPECT_NE(InputErrorMessage([&] {
              MergeBatchJson({shards[0], shards[0]}, {"a", "b"});
            }).find("already"),
            std::string::npos);
  BatchOptions other;
  other.timing.red_min = 40;
  other.shard = Shard{2, 3};
  const auto odd = BatchJson(TimeVideos(some, other), other);
  EXPECT_NE(InputErrorMessage([&] {
              MergeBatchJson({shards[0], odd}, {"a", "b"});
            }).find("settings differ"),
            std::string::npos);
  std::string error;
  Shard s;
  EXPECT_FALSE(ParseShard("4/3", &s, &error));
  EXPECT_FALSE(ParseShard("1/0", &s, &error));
  EXPECT_FALSE(ParseShard("1-3", &s, &error));
  EXPECT_TRUE(ParseShard("2/3", &s, &error));
}

TEST_F(SuiteTest, BadVideosInABatchAreReportedAndTheOthersStillTimed) {
  const auto dir = ScratchDir("timing_batch_bad");
  const std::string empty = WriteText(dir / "empty.mp4", "");
  const std::string text = WriteText(dir / "table.mp4", "not a video\n");
  const std::string missing = (dir / "missing.mp4").string();
  const std::string good = Find("30cfr_h264_pierce.mp4");
  BatchOptions o;
  o.jobs = 2;
  const auto outcomes = TimeVideos({empty, good, text, missing}, o);
  ASSERT_EQ(outcomes.size(), 4u);
  EXPECT_EQ(outcomes[0].error, empty + ": empty file (0 bytes), not a video");
  EXPECT_TRUE(outcomes[1].timing);
  EXPECT_NE(outcomes[2].error.find(text + ": not a readable video"), std::string::npos);
  EXPECT_EQ(outcomes[3].error, missing + ": no such file");
  const OutputTable table = BatchTable(outcomes);
  EXPECT_EQ(table.rows.size(), 4u);
  EXPECT_EQ(table.columns[0], "video");
}

TEST_F(SuiteTest, JsonRoundTripsAndReviewFilesAreDeterministic) {
  const VideoTiming t = TimeVideo(Find("60vfr_h264_cut.mp4"), {});
  EXPECT_TRUE(t.vfr);
  EXPECT_GT(t.max_frame_gap_s, 1.5 * t.median_frame_interval_s);  // a dropped frame
  EXPECT_EQ(ToJson(VideoTimingFromJson(ToJson(t))), ToJson(t));
  const auto a = ScratchDir("review_a"), b = ScratchDir("review_b");
  const ReviewFiles fa = WriteReview(t, a.string());
  const ReviewFiles fb = WriteReview(t, b.string());
  for (auto [x, y] : {std::pair{fa.signals_svg, fb.signals_svg},
                      {fa.signals_png, fb.signals_png},
                      {fa.sheet_png, fb.sheet_png}}) {
    const std::string bytes = stemcut::testing::ReadText(x);
    EXPECT_GT(bytes.size(), 1000u) << x;
    EXPECT_EQ(bytes, stemcut::testing::ReadText(y)) << x;
  }
  EXPECT_EQ(stemcut::testing::ReadText(fa.sheet_png).substr(1, 3), "PNG");
  EXPECT_NE(stemcut::testing::ReadText(fa.signals_svg).find("<svg"), std::string::npos);
}

// The review plot's panels share one time axis: each event's marker stands
// at one pixel column in every panel, the columns follow the events' order,
// and the first frame's point is at one column in every panel.
TEST_F(SuiteTest, TheReviewPlotsPanelsShareOneTimeAxis) {
  const VideoTiming t = TimeVideo(Find("60vfr_h264_cut.mp4"), {});
  ASSERT_EQ(t.signals.size(), 3u);
  const std::string svg =
      stemcut::testing::ReadText(WriteReview(t, ScratchDir("review_axis").string()).signals_svg);
  // Okabe-Ito colours of the markers (review.cc) and of the signal.
  const std::pair<EventKind, const char*> colours[] = {{EventKind::kLaserOn, "#D55E00"},
                                                       {EventKind::kPierce, "#009E73"},
                                                       {EventKind::kLaserOff, "#E69F00"}};
  std::vector<double> columns;
  for (const auto& [kind, colour] : colours) {
    SCOPED_TRACE(ToString(kind));
    ASSERT_TRUE(t.at(kind).event);
    std::set<long> column;        // to 0.01 px
    std::vector<double> bottoms;  // where each vertical segment starts
    for (const auto& line : stemcut::testing::Polylines(svg, colour)) {
      if (line.size() != 2 || line[0].first != line[1].first) continue;  // vertical segments only
      column.insert(std::lround(line[0].first * 100));
      bottoms.push_back(std::min(line[0].second, line[1].second));
    }
    ASSERT_EQ(column.size(), 1u) << "one column for the event in every panel";
    // It spans all three panels (the figure is 690 px tall, panels stacked).
    ASSERT_FALSE(bottoms.empty());
    EXPECT_GT(*std::max_element(bottoms.begin(), bottoms.end()) -
                  *std::min_element(bottoms.begin(), bottoms.end()),
              300.0);
    columns.push_back(*column.begin() / 100.0);
  }
  EXPECT_TRUE(std::is_sorted(columns.begin(), columns.end()));
  // Pixels per second from laser_on to laser_off match the events' times:
  // one linear mapping from time to column.
  const double on = t.at(EventKind::kLaserOn).event->time_s,
               pierce = t.at(EventKind::kPierce).event->time_s,
               off = t.at(EventKind::kLaserOff).event->time_s;
  EXPECT_NEAR((columns[1] - columns[0]) / (pierce - on), (columns[2] - columns[0]) / (off - on),
              0.5);
  std::set<long> first_points;
  for (const auto& line : stemcut::testing::Polylines(svg, "#0072B2")) {
    if (line.size() > 10) first_points.insert(std::lround(line.front().first * 100));
  }
  EXPECT_EQ(first_points.size(), 1u) << "the first frame at one column in every panel";
}

// What the detector reports on the standard suite, rounded well above the
// last bits a compiler may change: event frames, refined times to 0.1 ms,
// scores to a unit, regions, absent events. FNV-1a over that text.
uint64_t OutputDigest(const std::vector<VideoTiming>& timings) {
  std::string text;
  for (const VideoTiming& t : timings) {
    text += std::filesystem::path(t.path).filename().string();
    text += fmt::format(" fps:{:.3f} vfr:{}", t.info.fps_nominal, t.vfr);
    for (EventKind k : kEventKinds) {
      const auto& e = t.at(k).event;
      if (!e) {
        text += fmt::format(" {}:-", ToString(k));
        continue;
      }
      text += fmt::format(" {}:{}:{:.0f}:{:.0f}", ToString(k), e->frame, std::round(e->score),
                          e->refined_time_s ? std::round(*e->refined_time_s * 1e4) : -1.0);
    }
    for (const auto& roi : t.rois) text += roi ? " " + roi->ToString() : " -";
    text += "\n";
  }
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return h;
}

// The digest of that output for each algorithm version. When the detector's
// output changes, cached timings are stale: bump kTimingAlgorithmVersion
// (batch.h) and add a row here, never edit an old one.
struct RecordedOutput {
  int version;
  uint64_t digest;
};
constexpr RecordedOutput kRecordedOutputs[] = {
    {3, 0x60dbf775e86b40d7ull},
    // 4: an exit close to the glow (inside the spot's box) is looked for level
    // with the glow when none lies beyond the box; a partly exposed laser_on
    // frame is left out of the pierce's spill level; a fall whose edge is
    // lost in the next frame (smeared by a long exposure) counts as going on,
    // and the frames that had moved beyond the shake just before the detach
    // frame join the release-time fit.
    {4, 0x594c4dbe9284e31full},
    // 5: a variable-rate stream's fps_nominal is the rate of its median frame
    // interval, not the container's average (from here the digest covers
    // fps_nominal and vfr too).
    {5, 0x0fdfe9f278ecd43bull},
    // 6: the laser_on frame is left out of the pierce's spill level also when
    // the exit region shows less than off_fraction of the next frame's spill
    // (a glow that saturates the spot hides a partly exposed laser_on frame);
    // a rise under exit_min_rise counts when it is sudden (exit_min_step); an
    // exit in the glow's halo is found by its one-sided step; the exit is
    // never on the fruit. On the suite only pierce scores move.
    {6, 0x4f5edf8e2a66b6daull},
    // 7: an exit that first lights on the detach frame or later is no pierce
    // (the fall lit it). No suite video has one, so the digest is 6's; the
    // rule is tested on the independent generator's scene that showed it
    // (CTest video.pierce_lit_by_the_fall).
    {7, 0x4f5edf8e2a66b6daull},
    // 8: an automatic exit candidate must rise exit_min_rise over its own
    // level through the glow's spill (halo cells at the threshold are not
    // exits); the halo search takes a sudden exit_min_step that climbs to
    // exit_min_rise when the cell towards the core stays dark; given or
    // found, an exit region whose brightest cell is halo is read cell by
    // cell over each cell's spill. The suite's output is unchanged; the
    // rules are tested on the independent generator's scenes that showed
    // them (CTest video.scene_regressions).
    {8, 0x4f5edf8e2a66b6daull},
    // 9: the fall is timed before the exit region is looked for: an
    // automatic exit must have risen exit_min_step over its spill before the
    // fall, and the pierce is looked for only before the fall (light that
    // comes as the fruit falls is the fall's, and hid fainter pierces before
    // it). Version 7's rule, a pierce on or after the detach frame dropped,
    // is part of this. The suite's output is unchanged (CTest
    // video.scene_regressions, video.pierce_lit_by_the_fall).
    {9, 0x4f5edf8e2a66b6daull},
    // 10: a pierce whose step stays under exit_min_rise and that crosses it
    // only on the climb after (the hole widening) is the sudden step before
    // the crossing; an automatic exit cell that rises less than
    // exit_min_rise over its spill counts when it steps suddenly by
    // exit_min_step, and the exit region is not grown into the halo; frames
    // before the detach frame join the release fit only while each is lower
    // than the next by more than the shake. The suite's output is unchanged
    // (CTest video.scene_regressions).
    {10, 0x4f5edf8e2a66b6daull},
};

TEST_F(SuiteTest, AChangeInTheDetectorsOutputComesWithANewAlgorithmVersion) {
  std::vector<std::string> paths;
  std::vector<VideoTruth> truths;
  WriteAll(&paths, &truths);
  BatchOptions options;
  options.jobs = 2;
  std::vector<VideoTiming> timings;
  for (const auto& o : TimeVideos(paths, options)) {
    ASSERT_TRUE(o.timing) << o.error;
    timings.push_back(*o.timing);
  }
  const uint64_t digest = OutputDigest(timings);
  const RecordedOutput& latest = kRecordedOutputs[std::size(kRecordedOutputs) - 1];
  EXPECT_EQ(latest.version, kTimingAlgorithmVersion) << "add a row for the new version";
  EXPECT_EQ(latest.digest, digest) << fmt::format(
      "the detector's output on the standard suite changed (digest 0x{:x}): bump "
      "kTimingAlgorithmVersion and add {{{}, 0x{:x}ull}} to kRecordedOutputs",
      digest, kTimingAlgorithmVersion + 1, digest);
  // A version may also be bumped for a change the suite does not show (its
  // digest then repeats): the cache must not keep results the detector no
  // longer gives.
  for (size_t i = 1; i < std::size(kRecordedOutputs); ++i) {
    EXPECT_GT(kRecordedOutputs[i].version, kRecordedOutputs[i - 1].version);
  }
}

TEST(TimingConfig, ReadsRoisSettingsAndVideosRelativeToTheFile) {
  const auto dir = ScratchDir("timing_config");
  const std::string path =
      WriteText(dir / "session.yaml",
                "timing:\n  roi: {spot: [10, 20, 30, 40], fruit: [1, 2, 3, 4]}\n"
                "  capture_fps: 240\n  on_min_rise: 50\nvideos: [a.mp4, sub/b.mp4]\n");
  const TimingConfig c = ReadTimingConfig(path);
  EXPECT_EQ(c.timing.spot->ToString(), "10,20,30,40");
  EXPECT_FALSE(c.timing.exit);
  EXPECT_EQ(c.timing.fruit->ToString(), "1,2,3,4");
  EXPECT_EQ(c.timing.capture_fps, 240);
  EXPECT_EQ(c.timing.on_min_rise, 50);
  ASSERT_EQ(c.videos.size(), 2u);
  EXPECT_EQ(c.videos[1], (dir / "sub/b.mp4").string());
  const std::string bad = WriteText(dir / "bad.yaml", "timing:\n  roi: {spot: [10, 20, 30]}\n");
  EXPECT_EQ(InputErrorMessage([&] { ReadTimingConfig(bad); }),
            bad +
                ":2 (timing.roi.spot): expected [x, y, w, h] with x, y ≥ 0, w, h > 0 and x + w, y "
                "+ h ≤ 100000 px for 'timing.roi.spot'");
  // A region at INT_MAX would overflow x + w: refused as the command line's --roi is.
  const std::string huge =
      WriteText(dir / "huge.yaml", "timing:\n  roi: {spot: [2147483647, 0, 2147483647, 5]}\n");
  EXPECT_NE(InputErrorMessage([&] {
              ReadTimingConfig(huge);
            }).find(":2 (timing.roi.spot): expected [x, y, w, h]"),
            std::string::npos);
  const std::string unknown = WriteText(dir / "unknown.yaml", "timing:\n  treshold: 3\n");
  EXPECT_NE(InputErrorMessage([&] {
              ReadTimingConfig(unknown);
            }).find(":2 (timing.treshold): unknown key"),
            std::string::npos);
}

TEST(Roi, ParsesFourIntegersAndRefusesAnythingElse) {
  Roi r;
  std::string error;
  EXPECT_TRUE(ParseRoi("1,2,3,4", &r, &error));
  EXPECT_EQ(r.ToString(), "1,2,3,4");
  for (const char* bad : {"1,2,3", "1,2,3,4,5", "a,2,3,4", "1,2,0,4", "-1,2,3,4", ""}) {
    EXPECT_FALSE(ParseRoi(bad, &r, &error)) << bad;
  }
}

}  // namespace
}  // namespace stemcut::video
