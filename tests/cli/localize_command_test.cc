// stemcut synth scene, localize and localize-accuracy through the command
// table: the accuracy targets on a bounded synthetic suite, the chain from
// rendered clouds to a simulated harvest, and bad input as one line and exit 2
// with nothing written.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "run_cli.h"
#include "stemcut/cli/cli.h"
#include "stemcut/cli/commands.h"
#include "stemcut/localize/targets.h"
#include "test_util.h"

namespace stemcut::cli {
namespace {

namespace fs = std::filesystem;
using namespace stemcut::testing;  // ScratchDir, ReadText, WriteText, ...

TEST(LocalizeCli, BoundedSuiteMeetsTheAccuracyTargetsUnderEveryLight) {
  // 9 seeded scenes (3 per lighting preset) at 640 × 360: half the D415's
  // resolution, so twice its depth noise; a seed the thresholds were not
  // chosen on.
  const auto dir = ScratchDir("localize_cli_suite");
  const CliResult synth = RunCli({"synth", "scene", "--suite", dir.string(), "--scenes", "9",
                                  "--seed", "3", "--size", "640x360"});
  ASSERT_EQ(synth.code, kExitOk) << synth.err;
  LocalizeAccuracyCommandOptions o;
  o.scenes = {dir.string()};
  o.strict = true;
  o.format = OutputFormat::kJson;
  std::ostringstream out, err;
  Context ctx{out, err};
  std::vector<localize::AccuracySummary> sums;
  EXPECT_EQ(RunLocalizeAccuracy(o, ctx, &sums), kExitOk) << err.str();
  ASSERT_EQ(sums.size(), 4u);  // three presets and all
  for (const auto& s : sums) {
    EXPECT_EQ(s.scenes, s.group == "all" ? 9u : 3u) << s.group;
    EXPECT_GE(s.recall, 0.95) << s.group;
    EXPECT_GE(s.precision, 0.95) << s.group;
    EXPECT_LE(s.centre_error_max_mm, 5.0) << s.group;
    EXPECT_GT(s.ripe, 10u) << s.group;
  }
  EXPECT_EQ(sums[0].group, "low_indoor");
  EXPECT_EQ(sums[2].group, "indirect_sun");
  const nlohmann::json j = nlohmann::json::parse(out.str());
  EXPECT_EQ(j["scenes"].size(), 9u);
  EXPECT_NE(err.str().find("targets (≥ 0.95, ≥ 0.95, ≤ 5 mm) met"), std::string::npos) << err.str();
}

TEST(LocalizeCli, RenderedCloudsToTargetsToASimulatedHarvest) {
  const auto dir = ScratchDir("localize_cli_chain");
  const std::string scene_dir = (dir / "demo").string();
  ASSERT_EQ(RunCli({"synth", "scene", scene_dir, "--from-sim", SourcePath("data/sim/scene.yaml"),
                    "--size", "640x360", "--camera-format", "ply", "--lighting", "low_indoor"})
                .code,
            kExitOk);
  const std::string targets = (dir / "out" / "targets.csv").string(),
                    scene = (dir / "out" / "scene.yaml").string();
  const CliResult loc = RunCli({"localize", scene_dir + "/cam1.ply", scene_dir + "/cam2.ply",
                                "--rig", scene_dir + "/rig.yaml", "--targets-out", targets,
                                "--scene-out", scene, "--scene-template",
                                SourcePath("data/sim/scene.yaml"), "--format", "json", "-j", "2"});
  ASSERT_EQ(loc.code, kExitOk) << loc.err;
  EXPECT_EQ(loc.err, "");  // no warnings
  const nlohmann::json j = nlohmann::json::parse(loc.out);
  EXPECT_EQ(j["clusters"].size(), 11u);
  EXPECT_EQ(j["approach_below_mm"], 30.0);  // the template scene's tuned set
  EXPECT_EQ(localize::ReadTargetsCsv(targets).size(), 11u);
  const CliResult sim = RunCli({"sim", scene});
  EXPECT_EQ(sim.code, kExitOk) << sim.err;
  EXPECT_NE(sim.out.find("11/11 harvested"), std::string::npos) << sim.out;
  // The text and CSV forms.
  const CliResult text = RunCli({"localize", scene_dir + "/cam1.ply", scene_dir + "/cam2.ply",
                                 "--rig", scene_dir + "/rig.yaml"});
  EXPECT_NE(text.out.find("11 fruit from"), std::string::npos) << text.out;
  const CliResult csv = RunCli({"localize", scene_dir + "/cam1.ply", scene_dir + "/cam2.ply",
                                "--rig", scene_dir + "/rig.yaml", "--format", "csv"});
  EXPECT_EQ(csv.out.substr(0, csv.out.find('\n')),
            "cluster,x_mm,y_mm,z_bottom_mm,z_top_mm,points,cam1_points,cam2_points,box_x_m,box_y_m,"
            "box_z_m,in_travel,target_row");
}

TEST(LocalizeCli, BadInputIsOneLineExitTwoAndNothingWritten) {
  const auto dir = ScratchDir("localize_cli_bad");
  const std::string scene_dir = (dir / "s").string();
  ASSERT_EQ(
      RunCli({"synth", "scene", scene_dir, "--ripe", "2", "--unripe", "0", "--size", "320x180"})
          .code,
      kExitOk);
  const std::string cam1 = scene_dir + "/cam1.yaml", cam2 = scene_dir + "/cam2.yaml",
                    rig = scene_dir + "/rig.yaml";
  const std::string ply =
      WriteText(dir / "bad.ply",
                "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n");
  const std::string skewed = WriteText(dir / "skewed.yaml", ReadText(rig) + "");
  {
    std::string text = ReadText(rig);
    text.replace(text.find("[0, 1, 0]"), 9, "[0, 1.2, 0]");
    WriteText(skewed, text);
  }
  const std::string no_template = (dir / "none.yaml").string();
  const std::string targets = WriteText(dir / "targets.csv", "previous\n");
  const struct {
    std::vector<std::string> args;
    std::string expected;
  } cases[] = {
      {{"localize", ply, cam2, "--rig", rig, "--targets-out", targets},
       "stemcut localize: error: " + ply +
           ":3: the vertex element has no 'y' property (expected x y z red green blue)\n"},
      {{"localize", cam1, cam2, "--rig", skewed, "--targets-out", targets},
       "stemcut localize: error: " + skewed +
           ":6 (cameras[0].base_from_camera.rotation): the rotation is not orthonormal: max |RᵀR − "
           "I| = 0.44 (tolerance 0.0001); a transform with scale or shear is not rigid\n"},
      {{"localize", cam1, "--rig", rig, "--targets-out", targets},
       "stemcut localize: error: " + rig + ": the rig has 2 cameras, but 1 were given\n"},
      {{"localize", cam1, cam2, "--rig", rig, "--targets-out", targets, "--scene-out",
        (dir / "scene.yaml").string(), "--scene-template", no_template, "--params",
        SourcePath("data/sim/paper_demo_params.json")},
       "stemcut localize: error: " + no_template + ": no such file\n"},
  };
  for (const auto& c : cases) {
    const CliResult o = RunCli(c.args);
    EXPECT_EQ(o.code, kExitBadInput) << c.expected;
    EXPECT_EQ(o.err, c.expected);
    EXPECT_EQ(o.out, "");
    EXPECT_EQ(ReadText(targets), "previous\n");
  }
  EXPECT_FALSE(fs::exists(dir / "scene.yaml"));
  // Usage errors.
  const CliResult no_rig = RunCli({"localize", cam1, cam2});
  EXPECT_EQ(no_rig.code, kExitBadInput);
  EXPECT_NE(no_rig.err.find("--rig is required"), std::string::npos) << no_rig.err;
  EXPECT_EQ(RunCli({"synth", "scene", (dir / "x").string(), "--lighting", "moonlight"}).code,
            kExitBadInput);
  const CliResult both =
      RunCli({"synth", "scene", (dir / "y").string(), "--suite", (dir / "z").string()});
  EXPECT_EQ(both.code, kExitBadInput);
  EXPECT_EQ(both.err,
            "stemcut synth scene: error: give either an output directory or --suite DIR\n");
  fs::create_directories(dir / "empty");
  EXPECT_EQ(RunCli({"localize-accuracy", (dir / "empty").string()}).err,
            "stemcut localize-accuracy: error: " + (dir / "empty").string() +
                ": no truth.json here or in its subdirectories\n");
  EXPECT_NE(RunCli({"help"}).out.find("localize-accuracy  accuracy of `stemcut localize`"),
            std::string::npos);
}

}  // namespace
}  // namespace stemcut::cli
