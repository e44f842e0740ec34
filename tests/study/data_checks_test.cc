// A study with one mis-timed video: rendered noisy (its events are far weaker
// than the other videos') and showing a pierce 3.6 times sooner than its
// setting's other trials. The run flags it at the video and at the trial, the
// report's first section lists both, strict mode stops, and an exclusion
// with a reason takes it out and is shown.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "stemcut/study/run.h"
#include "stemcut/synth/trial_video.h"
#include "test_util.h"

namespace stemcut::study {
namespace {

namespace fs = std::filesystem;
using namespace stemcut::testing;  // ScratchDir, ReadText, WriteText, ...
using ::testing::HasSubstr;

constexpr double kStemMm = 2.2;
constexpr int kBadTrial = 5;  // the second trial at 0.9 mm

// 12 pierce trials at three spot diameters, each with its video; C_p follows
// a peaked curve with a few percent of scatter.
fs::path MakeStudy(const std::string& name) {
  const fs::path dir = ScratchDir(name);
  fs::create_directories(dir / "videos");
  std::string table =
      "trial_id,session,experiment,spot_diameter_mm,stem_diameter_mm,pierce_time_s,video\n";
  const double spots[] = {0.6, 0.9, 1.3};
  const double scatter[] = {1.0, 1.07, 0.94, 1.03};
  int id = 0;
  for (double d : spots) {
    for (double s : scatter) {
      const double cp = 3.0 * std::exp(-std::pow(std::log(d / 0.85), 2)) * s;  // t_p 0.5-1.2 s
      synth::TrialVideoOptions v;
      v.fps = 60.0;
      v.duration_s = 2.0;
      v.laser_on_s = 0.3;
      v.max_on_time_s = 1.6;
      v.seed = 40 + id;
      v.pierce_time_s = std::round(kStemMm * d / cp * 1000.0) / 1000.0;
      if (id == kBadTrial) {
        v.pierce_time_s = *v.pierce_time_s / 3.6;
        v.noise_sigma = 22.0;
      }
      const std::string video = "videos/t" + std::to_string(id) + ".mp4";
      synth::WriteTrialVideo((dir / video).string(), v);
      table += "t" + std::to_string(id) + ",lab,spot_fine," + std::to_string(d) + ",2.2,," + video +
               "\n";
      ++id;
    }
  }
  WriteText(dir / "trials.csv", table);
  return dir;
}

std::string Manifest(const fs::path& dir, const std::string& checks) {
  return WriteText(dir / "study.yaml",
                   "study: checks\ntables: [trials.csv]\nfits:\n  - {name: cp, tables: "
                   "[trials.csv], model: auto, bootstrap: 0}\n" +
                       checks + "outputs: {fits: out/fits, reports: out/reports}\n");
}

TEST(DataChecks, AMisTimedVideoIsFlaggedAtTheVideoAndTheTrialAndListedFirst) {
  const fs::path dir = MakeStudy("checks_flagged");
  RunOptions options;
  const StudyResult r = RunStudy(ReadManifest(Manifest(dir, "")), options);
  bool video_flag = false, trial_flag = false;
  for (const DataFlag& f : r.flags) {
    if (f.check == DataCheck::kWeakEvent && f.item == "videos/t5.mp4") video_flag = true;
    if (f.check == DataCheck::kTrialOutlier && f.item == "t5") trial_flag = true;
    EXPECT_THAT(f.item, ::testing::AnyOf("videos/t5.mp4", "t5")) << f.Text();
  }
  EXPECT_TRUE(video_flag);
  EXPECT_TRUE(trial_flag);
  // The report's first section, before the provenance, lists both.
  const std::string html = ReadText(dir / "out/reports/index.html");
  const size_t checks = html.find("<h2>Data checks and warnings</h2>");
  const size_t provenance = html.find("<h2>Provenance</h2>");
  ASSERT_NE(checks, std::string::npos);
  ASSERT_LT(checks, provenance);
  const std::string first = html.substr(checks, provenance - checks);
  EXPECT_THAT(first, HasSubstr("weak_event"));
  EXPECT_THAT(first, HasSubstr("videos/t5.mp4"));
  EXPECT_THAT(first, HasSubstr("trial_outlier"));
  EXPECT_THAT(first, HasSubstr("trial t5"));
  const std::string md = ReadText(dir / "out/reports/report.md");
  EXPECT_LT(md.find("## Data checks and warnings"), md.find("## Provenance"));
  // The answer comes first, with a count of what to look at.
  EXPECT_LT(md.find("## Summary"), md.find("## Data checks and warnings"));
  EXPECT_THAT(md, HasSubstr("| optimum spot diameter D* (fit cp) | "));
  EXPECT_THAT(md,
              HasSubstr(fmt::format("| to look at | {} data flags, 0 exclusions", r.flags.size())));
  EXPECT_THAT(ReadText(dir / "out/fits/run.json"), HasSubstr("\"check\": \"trial_outlier\""));
  EXPECT_THAT(ReadText(dir / "out/fits/cp.json"), HasSubstr("\"item\": \"t5\""));
  // The fit is told apart from a clean one: its reason or its flags are in the outputs.
  EXPECT_FALSE(r.fits[0].result.flags.empty());
}

TEST(DataChecks, StrictStopsAndLeavesNoOutputs) {
  const fs::path dir = MakeStudy("checks_strict");
  const std::string message = InputErrorMessage(
      [&] { RunStudy(ReadManifest(Manifest(dir, "checks: {strict: true}\n")), {}); });
  EXPECT_THAT(message, HasSubstr("strict: 1 data flag after timing the videos, the first: "
                                 "weak_event: video videos/t5.mp4"));
  EXPECT_FALSE(fs::exists(dir / "out/fits"));
  // --strict (RunOptions) does the same for a manifest without the key.
  RunOptions options;
  options.strict = true;
  EXPECT_THAT(InputErrorMessage([&] { RunStudy(ReadManifest(Manifest(dir, "")), options); }),
              HasSubstr("strict: "));
}

TEST(DataChecks, AnExcludedVideoTakesItsTrialOutAndIsShownWithItsReason) {
  const fs::path dir = MakeStudy("checks_excluded");
  const StudyResult r = RunStudy(
      ReadManifest(Manifest(dir,
                            "checks:\n  strict: true\n  exclude:\n    - {video: videos/t5.mp4, "
                            "reason: \"camera knocked during the trial\"}\n")),
      {});
  EXPECT_TRUE(r.flags.empty()) << r.flags.front().Text();
  ASSERT_EQ(r.fits.size(), 1u);
  EXPECT_EQ(r.fits[0].result.data.points.size(), 11u);
  const std::string html = ReadText(dir / "out/reports/index.html");
  EXPECT_THAT(html, HasSubstr("camera knocked during the trial"));
  EXPECT_THAT(ReadText(dir / "out/fits/run.json"),
              HasSubstr("\"reason\": \"camera knocked during the trial\""));
  // An exclusion that names nothing of the study is an error, not a no-op.
  EXPECT_THAT(InputErrorMessage([&] {
                RunStudy(ReadManifest(Manifest(
                             dir, "checks:\n  exclude:\n    - {trial: t99, reason: typo}\n")),
                         {});
              }),
              HasSubstr("checks.exclude: no trial 't99' in the study's tables"));
  EXPECT_THAT(InputErrorMessage(
                  [&] { ReadManifest(Manifest(dir, "checks:\n  exclude:\n    - {trial: t1}\n")); }),
              HasSubstr("missing key 'reason'"));
}

// The engineer looks at t5's frames, sets its pierce by hand with a reason,
// and gives it the exit region the other videos found: the joined table,
// the fit, timing.json, run.json and the report follow and show it.
TEST(Corrections, AnEventSetByHandIsUsedMarkedAndListed) {
  const fs::path dir = MakeStudy("checks_corrected");
  const double cp = 3.0 * std::exp(-std::pow(std::log(0.9 / 0.85), 2)) * 1.07;
  const double true_pierce_s = std::round(kStemMm * 0.9 / cp * 1000.0) / 1000.0;
  WriteText(dir / "corrections.csv",
            "video,event,time_s,who,why\n"
            "videos/t5.mp4,pierce," +
                fmt::format("{:.4f}", 0.3 + true_pierce_s) +
                ",AB,\"noisy clip; light through the stem first at frame 58\"\n"
                "videos/t2.mp4,detach,none,AB,the fruit never fell (a pierce trial)\n");
  const std::string manifest = Manifest(dir,
                                        "videos:\n  corrections: corrections.csv\n  regions:\n"
                                        "    videos/t5.mp4: {exit: [206, 70, 18, 18]}\n");
  const StudyResult r = RunStudy(ReadManifest(manifest), {});
  for (const DataFlag& f : r.flags) {
    EXPECT_NE(f.check, DataCheck::kTrialOutlier) << f.Text();
    EXPECT_THAT(f.detail, ::testing::Not(HasSubstr("pierce")))
        << "a pierce set by hand is not weak: " << f.Text();
  }
  const video::VideoTiming* t5 = nullptr;
  for (const auto& o : r.videos) {
    if (o.path == "videos/t5.mp4") t5 = &*o.timing;
  }
  ASSERT_NE(t5, nullptr);
  ASSERT_TRUE(t5->at(video::EventKind::kPierce).correction);
  EXPECT_EQ(t5->at(video::EventKind::kPierce).correction->who, "AB");
  ASSERT_TRUE(t5->pierce_time_s);
  EXPECT_NEAR(*t5->pierce_time_s, true_pierce_s, 1.0 / 60.0 + 1e-9);  // laser_on within a frame
  EXPECT_TRUE(t5->roi_given[static_cast<int>(video::RoiKind::kExit)]);
  // The joined table carries the corrected time into the fit.
  const std::string joined = ReadText(dir / "out/fits/tables/trials.csv");
  const size_t row = joined.find("\nt5,");
  ASSERT_NE(row, std::string::npos);
  std::vector<std::string> fields;
  std::stringstream line(joined.substr(row + 1, joined.find('\n', row + 1) - row - 1));
  for (std::string f; std::getline(line, f, ',');) fields.push_back(f);
  ASSERT_GE(fields.size(), 6u);
  EXPECT_NEAR(std::stod(fields[5]), *t5->pierce_time_s, 1e-9) << joined;  // pierce_time_s
  const std::string timing = ReadText(dir / "out/fits/timing.json");
  EXPECT_THAT(timing,
              HasSubstr("\"why\": \"noisy clip; light through the stem first at frame 58\""));
  EXPECT_THAT(ReadText(dir / "out/fits/run.json"), HasSubstr("\"event\": \"detach\""));
  const std::string html = ReadText(dir / "out/reports/index.html");
  const std::string first = html.substr(0, html.find("<h2>Provenance</h2>"));
  EXPECT_THAT(first, HasSubstr("2 events set by hand"));
  EXPECT_THAT(first, HasSubstr("the fruit never fell (a pierce trial)"));
  // A correction must name a video of the study, an event and a reason.
  WriteText(dir / "corrections.csv",
            "video,event,time_s,who,why\nvideos/t55.mp4,pierce,1.0,AB,typo\n");
  EXPECT_THAT(
      InputErrorMessage([&] { RunStudy(ReadManifest(manifest), {}); }),
      HasSubstr("corrections.csv:2:1 (video): correction: no video 'videos/t55.mp4' in the study"));
  WriteText(dir / "corrections.csv",
            "video,event,time_s,who,why\nvideos/t5.mp4,pierced,1.0,AB,typo\n");
  EXPECT_THAT(
      InputErrorMessage([&] { RunStudy(ReadManifest(manifest), {}); }),
      HasSubstr("expected an event (laser_on, pierce, detach or laser_off), got 'pierced'"));
  WriteText(dir / "corrections.csv", "video,event,time_s,who,why\nvideos/t5.mp4,pierce,1.0,AB,\n");
  EXPECT_THAT(InputErrorMessage([&] { RunStudy(ReadManifest(manifest), {}); }),
              HasSubstr("expected why the event is corrected"));
  WriteText(dir / "corrections.csv",
            "video,event,time_s,who,why\nvideos/t5.mp4,pierce,99,AB,late\n");
  EXPECT_THAT(InputErrorMessage([&] { RunStudy(ReadManifest(manifest), {}); }),
              HasSubstr("pierce set to 99 s, after the end of"));
}

}  // namespace
}  // namespace stemcut::study
