// `stemcut synth video`, `time`, `time-merge` and `time-accuracy` end to end
// through the command table.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "stemcut/cli/cli.h"
#include "test_util.h"

namespace stemcut::cli {
namespace {

using stemcut::testing::ReadText;
using stemcut::testing::ScratchDir;
using stemcut::testing::WriteText;

int RunCli(std::vector<std::string> args, std::string* out = nullptr, std::string* err = nullptr) {
  std::ostringstream o, e;
  Context ctx{o, e};
  const int code = Run(std::move(args), ctx);
  if (out) *out = o.str();
  if (err) *err = e.str();
  return code;
}

TEST(TimeCommand, SynthThenTimeThenAccuracy) {
  const auto dir = ScratchDir("cli_time");
  const std::string video = (dir / "cut.mp4").string();
  ASSERT_EQ(RunCli({"synth", "video", video, "--fps", "60", "--cut-time", "0.7", "--pierce-time",
                    "0.3", "--duration", "1.8", "--seed", "3"}),
            kExitOk);
  EXPECT_TRUE(std::filesystem::exists(dir / "cut.truth.json"));
  const std::string result = (dir / "result.json").string();
  std::string err;
  ASSERT_EQ(RunCli({"time", video, "--no-cache", "-o", result}, nullptr, &err), kExitOk) << err;
  const auto doc = nlohmann::json::parse(ReadText(result));
  ASSERT_EQ(doc.at("videos").size(), 1u);
  const auto& v = doc.at("videos")[0];
  for (const char* key :
       {"path", "fps_nominal", "vfr", "frames", "events", "pierce_time_s", "cut_time_s"}) {
    EXPECT_TRUE(v.contains(key)) << key;
  }
  for (const char* event : {"laser_on", "pierce", "detach", "laser_off"}) {
    ASSERT_FALSE(v.at("events").at(event).is_null()) << event;
    for (const char* key :
         {"time_s", "frame", "time_lo_s", "time_hi_s", "score", "refined_time_s"}) {
      EXPECT_TRUE(v.at("events").at(event).contains(key)) << event << "." << key;
    }
  }
  std::string table;
  ASSERT_EQ(RunCli({"time-accuracy", result, "--format", "csv", "--strict"}, &table, &err), kExitOk)
      << err;
  EXPECT_NE(table.find("detach,1,1,1,1,0,"), std::string::npos) << table;
  // CSV: one row per video, joinable on `video`.
  std::string csv;
  ASSERT_EQ(RunCli({"time", video, "--no-cache", "--format", "csv"}, &csv), kExitOk);
  EXPECT_EQ(csv.substr(0, 6), "video,");
  EXPECT_NE(csv.find(video + ","), std::string::npos);
}

// The review directory's settings.json is a config file: timing again with
// --config gives the same document, regions and capture rate included.
TEST(TimeCommand, TheReviewSettingsFileIsAConfigTheCommandReadsBack) {
  const auto dir = ScratchDir("time_settings_round_trip");
  const std::string video = (dir / "v.mp4").string();
  ASSERT_EQ(
      RunCli({"synth", "video", video, "--fps", "60", "--pierce-time", "0.4", "--duration", "1.5"}),
      kExitOk);
  std::string first, second, err;
  ASSERT_EQ(RunCli({"time", video, "--no-cache", "--roi", "spot=100,50,40,30", "--capture-fps",
                    "120", "--review", (dir / "review").string()},
                   &first, &err),
            kExitOk)
      << err;
  const std::string settings = (dir / "review" / "settings.json").string();
  ASSERT_EQ(RunCli({"time", "--config", settings, video, "--no-cache"}, &second, &err), kExitOk)
      << err;
  EXPECT_EQ(nlohmann::json::parse(first).at("settings"),
            nlohmann::json::parse(second).at("settings"));
  EXPECT_EQ(first, second);
  const nlohmann::json written = nlohmann::json::parse(ReadText(settings));
  EXPECT_EQ(written.at("timing").at("roi").at("spot"), nlohmann::json({100, 50, 40, 30}));
}

TEST(TimeCommand, BadVideosExitTwoNamingEachFileAndTheRestIsStillWritten) {
  const auto dir = ScratchDir("cli_time_bad");
  const std::string good = (dir / "good.mp4").string();
  ASSERT_EQ(RunCli({"synth", "video", good, "--duration", "1.2"}), kExitOk);
  const std::string empty = WriteText(dir / "zero.mp4", "");
  const std::string missing = (dir / "nowhere.mp4").string();
  const std::string out = (dir / "out.json").string();
  std::string err;
  EXPECT_EQ(RunCli({"time", empty, good, missing, "--no-cache", "-o", out}, nullptr, &err),
            kExitBadInput);
  EXPECT_NE(err.find("stemcut time: error: " + empty + ": empty file (0 bytes), not a video\n"),
            std::string::npos);
  EXPECT_NE(err.find("stemcut time: error: " + missing + ": no such file\n"), std::string::npos);
  const auto doc = nlohmann::json::parse(ReadText(out));
  ASSERT_EQ(doc.at("videos").size(), 3u);
  EXPECT_TRUE(doc.at("videos")[0].contains("error"));
  EXPECT_FALSE(doc.at("videos")[1].at("events").at("laser_on").is_null());
  // An ROI outside the frame and a malformed one.
  EXPECT_EQ(RunCli({"time", good, "--no-cache", "--roi", "spot=380,0,50,50"}, nullptr, &err),
            kExitBadInput);
  EXPECT_NE(err.find(good + ": ROI spot=380,0,50,50 lies outside the 384x216 frame"),
            std::string::npos)
      << err;
  EXPECT_EQ(RunCli({"time", good, "--roi", "glow=1,2,3,4"}, nullptr, &err), kExitBadInput);
  EXPECT_NE(err.find("--roi expects spot="), std::string::npos) << err;
  // Each --roi takes one region, so videos may follow it.
  std::string json;
  EXPECT_EQ(RunCli({"time", "--no-cache", "--roi", "spot=1,2,30,40", "--roi", "exit=5,6,7,8", good},
                   &json, &err),
            kExitOk)
      << err;
  const auto rois = nlohmann::json::parse(json).at("videos")[0].at("rois");
  EXPECT_EQ(rois.at("spot").at("w"), 30);
  EXPECT_EQ(rois.at("exit").at("source"), "given");
  EXPECT_EQ(RunCli({"time", good, "--shard", "3/2"}, nullptr, &err), kExitBadInput);
  EXPECT_EQ(RunCli({"time"}, nullptr, &err), kExitBadInput);
  EXPECT_NE(err.find("no videos given"), std::string::npos);
}

TEST(TimeCommand, ShardRunsMergeToTheWholeRun) {
  const auto dir = ScratchDir("cli_time_shards");
  std::vector<std::string> videos;
  for (int i = 0; i < 3; ++i) {
    videos.push_back((dir / ("v" + std::to_string(i) + ".mp4")).string());
    ASSERT_EQ(RunCli({"synth", "video", videos.back(), "--duration", "1.1", "--seed",
                      std::to_string(i + 1), "--pierce-time", std::to_string(0.3 + 0.1 * i)}),
              kExitOk);
  }
  auto time = [&](std::vector<std::string> extra, const std::string& out) {
    std::vector<std::string> args = {"time"};
    args.insert(args.end(), videos.begin(), videos.end());
    args.insert(args.end(), {"--no-cache", "-o", out});
    args.insert(args.end(), extra.begin(), extra.end());
    return RunCli(args);
  };
  const std::string whole = (dir / "whole.json").string(), a = (dir / "a.json").string(),
                    b = (dir / "b.json").string(), merged = (dir / "merged.json").string();
  ASSERT_EQ(time({}, whole), kExitOk);
  ASSERT_EQ(time({"--shard", "1/2", "-j", "2"}, a), kExitOk);
  ASSERT_EQ(time({"--shard", "2/2"}, b), kExitOk);
  ASSERT_EQ(RunCli({"time-merge", a, b, "-o", merged}), kExitOk);
  EXPECT_EQ(ReadText(merged), ReadText(whole));
}

TEST(TimeCommand, ShippedVideosAreTimedWithinOneFrameOfTheirTruth) {
  const auto dir = ScratchDir("cli_time_shipped");
  std::vector<std::string> args = {"time"};
  for (const char* name : {"trial01_pierce_30fps.mp4", "trial02_pierce_60fps_vfr.mp4",
                           "trial03_cut_120fps.mp4", "trial04_nopierce_30fps.mkv"}) {
    args.push_back(stemcut::testing::SourcePath(std::string("data/videos/") + name));
  }
  const std::string result = (dir / "shipped.json").string();
  args.insert(args.end(), {"--no-cache", "-j", "2", "-o", result});
  std::string err;
  ASSERT_EQ(RunCli(args, nullptr, &err), kExitOk) << err;
  ASSERT_EQ(RunCli({"time-accuracy", result, "--strict"}, nullptr, &err), kExitOk) << err;
  EXPECT_NE(err.find("meets the targets"), std::string::npos);
}

}  // namespace
}  // namespace stemcut::cli
