// `stemcut run` with a localization stage: the targets, the result and a sim
// scene beside the fits, the report's localization section with its figures,
// and the same bytes from a second run.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "run_json_keys.h"
#include "stemcut/core/atomic_file.h"
#include "stemcut/localize/cloud_io.h"
#include "stemcut/localize/targets.h"
#include "stemcut/sim/scene.h"
#include "stemcut/study/run.h"
#include "stemcut/synth/rgbd_scene.h"
#include "test_util.h"

namespace stemcut::study {
namespace {

namespace fs = std::filesystem;
using namespace stemcut::testing;  // ScratchDir, ReadText, WriteText, ...

TEST(LocalizeStage, RunWritesTargetsASimSceneAndTheReportSection) {
  const fs::path dir = ScratchDir("localize_stage");
  synth::RgbdSceneOptions o;
  o.fruit = synth::RandomFruitRow(12, 5, 2);
  o.width = 640, o.height = 360;
  const localize::Rig rig = synth::DefaultRig();
  const synth::RenderedScene scene = synth::RenderRgbdScene(o, rig);
  for (size_t k = 0; k < scene.frames.size(); ++k)
    localize::WriteRgbd(scene.frames[k], (dir / "cams").string(), rig.cameras[k].name);
  WriteFileAtomic(dir / "cams" / "rig.yaml", localize::RigYaml(rig));
  fs::copy_file(SourcePath("data/paper/table2_spot_coarse.csv"), dir / "table2.csv");
  const std::string manifest =
      WriteText(dir / "study.yaml",
                "study: harvest\ntables: [table2.csv]\nfits:\n  - {name: t2, tables: [table2.csv], "
                "model: lognormal, bootstrap: 0}\n"
                "localize:\n  cameras: [cams/cam1.yaml, cams/cam2.yaml]\n  rig: cams/rig.yaml\n  "
                "scene_template: " +
                    SourcePath("data/sim/scene.yaml") +
                    "\noutputs: {fits: out/fits, reports: out/reports}\n");
  std::vector<std::string> stages;
  RunOptions options;
  options.progress = [&](int k, int n, const std::string& what) {
    stages.push_back(std::to_string(k) + "/" + std::to_string(n) + " " + what);
  };
  const StudyResult r = RunStudy(ReadManifest(manifest), options);
  ASSERT_TRUE(r.localize);
  EXPECT_EQ(stages[6], "7/8 localizing fruit");
  EXPECT_EQ(stages[7], "8/8 writing the report");
  EXPECT_EQ(r.localize->result.clusters.size(), 5u);
  EXPECT_EQ(r.localize->params_label, "the schema's defaults");
  const auto targets = localize::ReadTargetsCsv((dir / "out/fits/localize/targets.csv").string());
  EXPECT_EQ(targets.size(), 5u);
  const sim::Scene s = sim::LoadScene((dir / "out/fits/localize/scene.yaml").string());
  EXPECT_EQ(s.fruit.size(), 5u);
  EXPECT_EQ(s.fruit[0].target.x_mm, targets[0].x_mm);
  // Provenance: the camera YAMLs and their PNGs, the rig.
  std::set<std::string> inputs;
  for (const auto& [path, digest] : r.inputs) inputs.insert(path);
  for (const char* f :
       {"cams/cam1.yaml", "cams/cam1_color.png", "cams/cam2_depth.png", "cams/rig.yaml"}) {
    EXPECT_TRUE(inputs.count(f)) << f;
  }
  const std::string html = ReadText(dir / "out/reports/index.html"),
                    md = ReadText(dir / "out/reports/report.md");
  EXPECT_NE(html.find("<h2>Fruit localization</h2>"), std::string::npos);
  EXPECT_NE(html.find("id=\"fig-localize_views\""), std::string::npos);
  EXPECT_NE(html.find("alt=\"palette references"), std::string::npos);
  EXPECT_NE(md.find("](figures/localize_colour.png)"), std::string::npos);
  EXPECT_TRUE(fs::file_size(dir / "out/reports/figures/localize_colour.png") > 1000);
  const nlohmann::json run = nlohmann::json::parse(ReadText(dir / "out/fits/run.json"));
  for (const ManifestKey& k : kManifestKeys) {
    if (k.section != "localize") continue;
    const std::string at = stemcut::testing::RunJsonPointer(k);
    EXPECT_TRUE(stemcut::testing::RunJsonHolds(run, at))
        << "localize." << k.key << " is not in run.json at " << at;
  }
  // Reproducible: a second run gives the same bytes.
  const std::string svg = ReadText(dir / "out/reports/figures/localize_views.svg");
  const std::string png = ReadText(dir / "out/reports/figures/localize_colour.png");
  const std::string json = ReadText(dir / "out/fits/localize/localize.json");
  RunStudy(ReadManifest(manifest), {});
  EXPECT_TRUE(ReadText(dir / "out/reports/report.md") == md);
  EXPECT_TRUE(ReadText(dir / "out/reports/index.html") == html);
  EXPECT_TRUE(ReadText(dir / "out/reports/figures/localize_views.svg") == svg);
  EXPECT_TRUE(ReadText(dir / "out/reports/figures/localize_colour.png") == png);
  EXPECT_TRUE(ReadText(dir / "out/fits/localize/localize.json") == json);
}

TEST(LocalizeStage, ManifestErrorsNameTheKey) {
  const fs::path dir = ScratchDir("localize_stage_manifest");
  WriteText(dir / "t.csv",
            "trial_id,experiment,spot_diameter_mm,stem_diameter_mm,pierce_time_s\nt1,spot_fine,0.5,"
            "2.2,1\n");
  const std::string base =
      "study: s\ntables: [t.csv]\nfits:\n  - name: f\n    tables: [t.csv]\noutputs: {fits: o, "
      "reports: r}\n";
  const std::string missing =
      WriteText(dir / "m.yaml", base + "localize:\n  cameras: [cam1.yaml]\n  rig: t.csv\n");
  EXPECT_NE(InputErrorMessage([&] {
              ReadManifest(missing);
            }).find(":8 (localize.cameras): 'localize.cameras': no such file: cam1.yaml"),
            std::string::npos);
  const std::string typo =
      WriteText(dir / "k.yaml", base + "localize:\n  cameras: [t.csv]\n  rigg: t.csv\n");
  EXPECT_NE(InputErrorMessage([&] {
              ReadManifest(typo);
            }).find(":9 (localize.rigg): unknown key 'localize.rigg'"),
            std::string::npos);
}

}  // namespace
}  // namespace stemcut::study
