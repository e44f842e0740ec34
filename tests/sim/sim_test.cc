// The host simulator: the shipped scene lands near the paper's demo, the
// overlaps and the tuned set save time, and every injected fault ends in its
// own alarm with the laser off and the safety invariants intact.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "stemcut/controller/config.h"
#include "stemcut/core/error.h"
#include "stemcut/paramio/param_files.h"
#include "stemcut/sim/simulate.h"
#include "test_util.h"

namespace stemcut::sim {
namespace {

const std::string kScene = testing::SourcePath("data/sim/scene.yaml");

SimOptions Baseline(const Scene& scene) {
  SimOptions o;
  o.params_label = scene.params_path;
  o.params = paramio::ReadParamFile(scene.params_path);
  return o;
}

TEST(Sim, ShippedSceneHarvestsElevenFruitNearThePapersCycleAndCut) {
  const Scene scene = LoadScene(kScene);
  ASSERT_EQ(scene.fruit.size(), 11u);
  const SimResult r = Simulate(scene, Baseline(scene));
  EXPECT_TRUE(r.invariants_held) << r.violation;
  EXPECT_EQ(r.harvest.harvested, 11u);
  EXPECT_EQ(r.harvest.final_state, controller::State::kIdle);
  EXPECT_FALSE(r.harvest.laser_on_at_end);
  // The paper: 5.56 s mean cycle, 2.88 s mean cut. Within 10%.
  EXPECT_NEAR(r.mean_cycle_s, 5.56, 0.556);
  EXPECT_NEAR(r.mean_cut_s, 2.88, 0.288);
  // Every stem parted at its drawn cut time (to a tick) and the laser went
  // off when its fruit crossed a beam: on-time = cut + fall, never more.
  for (uint32_t i = 0; i < r.harvest.cycles; ++i) {
    const plant::CycleRecord& c = r.harvest.records[i];
    EXPECT_TRUE(c.cut && c.harvested) << "fruit " << i + 1;
    EXPECT_NEAR(c.cut_s, r.drawn_cut_s[i], 0.002) << "fruit " << i + 1;
    const double fall_s = std::sqrt(2.0 * 60.0 / 9810.0);
    EXPECT_NEAR(c.laser_on_ms / 1000.0, static_cast<double>(c.cut_s) + fall_s, 0.003)
        << "fruit " << i + 1;
  }
  EXPECT_EQ(r.harvest.stray_laser_s, 0.0f);
}

TEST(Sim, OverlapsAndTheTunedSetEachShortenTheRun) {
  const Scene scene = LoadScene(kScene);
  const Comparison c = Compare(scene);
  ASSERT_EQ(c.runs.size(), 4u);  // baseline, baseline+overlap, tuned, tuned+overlap
  for (const SimResult& r : c.runs) {
    EXPECT_TRUE(r.invariants_held) << r.violation;
    EXPECT_EQ(r.harvest.harvested, 11u);
  }
  EXPECT_LT(c.runs[1].total_s, c.runs[0].total_s);
  EXPECT_LT(c.runs[3].total_s, c.runs[2].total_s);
  EXPECT_LT(c.runs[2].mean_cut_s, c.runs[0].mean_cut_s);  // the tuned spot cuts faster
  EXPECT_LT(c.runs[3].total_s, c.runs[0].total_s);
  const OutputTable t = ComparisonTable(c);
  EXPECT_EQ(t.rows.size(), 4u);
}

TEST(Sim, CompareRunsTheSetGivenAgainstTheScenesParams) {
  const Scene scene = LoadScene(kScene);
  // A candidate set with a 1.2 mm spot, beyond the optimum: C_p is lower
  // there, so every stem takes longer to cut than with the demo's 0.9 mm.
  nlohmann::json set =
      nlohmann::json::parse(testing::ReadText(testing::SourcePath("fits/paper/params.json")));
  set["fields"]["spot_diameter_mm"] = 1.2;
  const std::filesystem::path file = testing::ScratchDir("sim_compare") / "wide_spot.json";
  testing::WriteText(file, set.dump(2));
  const Comparison c = Compare(scene, file.string());
  ASSERT_EQ(c.runs.size(), 4u);
  EXPECT_EQ(c.runs[2].options.params_label, file.string());
  EXPECT_FLOAT_EQ(c.runs[2].options.params.spot_diameter_mm, 1.2f);
  EXPECT_GT(c.runs[2].mean_cut_s, c.runs[0].mean_cut_s);
  EXPECT_EQ(c.runs[2].harvest.harvested, 11u);
}

TEST(Sim, SameSceneSameResult) {
  const Scene scene = LoadScene(kScene);
  const SimResult a = Simulate(scene, Baseline(scene));
  const SimResult b = Simulate(scene, Baseline(scene));
  EXPECT_EQ(ToCsv(CycleTable(a)), ToCsv(CycleTable(b)));
}

struct FaultCase {
  plant::Fault fault;
  uint32_t fruit;
  controller::Alarm alarm;
  uint32_t harvested;
};

class SimFault : public ::testing::TestWithParam<FaultCase> {};

TEST_P(SimFault, EndsInItsAlarmWithTheLaserOff) {
  const FaultCase& f = GetParam();
  const Scene scene = LoadScene(kScene);
  SimOptions o = Baseline(scene);
  o.fault.fault = f.fault;
  o.fault.fruit = f.fruit;
  o.fault.after_s = 1.0f;
  const SimResult r = Simulate(scene, o);
  EXPECT_TRUE(r.invariants_held) << r.violation;
  EXPECT_EQ(r.harvest.final_state, controller::State::kAlarm);
  EXPECT_EQ(r.harvest.final_alarm, f.alarm) << controller::ToString(r.harvest.final_alarm);
  EXPECT_FALSE(r.harvest.laser_on_at_end);
  EXPECT_EQ(r.harvest.harvested, f.harvested);
  if (f.alarm == controller::Alarm::kCutTimeout) {
    // The laser stayed on exactly up to the on-time limit, not a tick longer.
    EXPECT_NEAR(r.harvest.records[f.fruit].laser_on_ms / 1000.0, o.params.laser_on_time_limit_s,
                0.002);
  }
  if (f.alarm == controller::Alarm::kInterlockOpen) {
    EXPECT_NEAR(r.harvest.records[f.fruit].laser_on_ms / 1000.0, 1.0, 0.005);
    // Off at the first tick that reads the open e-stop: no plant time passes
    // with the laser on and the chain open.
    EXPECT_EQ(r.harvest.laser_after_estop_s, 0.0f);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Faults, SimFault,
    ::testing::Values(
        FaultCase{plant::Fault::kBeamNeverBreaks, 2, controller::Alarm::kCutTimeout, 2},
        FaultCase{plant::Fault::kBeamStuck, 4, controller::Alarm::kBeamBlockedBeforeCut, 4},
        FaultCase{plant::Fault::kBeamStuck, 0, controller::Alarm::kBeamBlockedBeforeCut, 0},
        FaultCase{plant::Fault::kLensSwitchDead, 0, controller::Alarm::kHomeSwitchNotFound, 0},
        FaultCase{plant::Fault::kLensSwitchStuck, 0, controller::Alarm::kHomePullOffFailed, 0},
        FaultCase{plant::Fault::kEstopMidCut, 5, controller::Alarm::kInterlockOpen, 5},
        FaultCase{plant::Fault::kStemNeverCuts, 1, controller::Alarm::kCutTimeout, 1}),
    [](const ::testing::TestParamInfo<FaultCase>& p) {
      return std::string(plant::ToString(p.param.fault)) + "_fruit" +
             std::to_string(p.param.fruit + 1);
    });

TEST(Sim, FaultNamesRoundTrip) {
  // Every row of the fault table: its name reads back as it, and the enum's
  // values are the rows in order.
  for (size_t i = 0; i < std::size(plant::kAllFaults); ++i) {
    const plant::Fault want = plant::kAllFaults[i];
    EXPECT_EQ(static_cast<size_t>(want), i);
    plant::Fault f = plant::Fault::kNone;
    ASSERT_TRUE(plant::FaultFromString(plant::ToString(want), &f));
    EXPECT_EQ(f, want);
  }
  plant::Fault f;
  EXPECT_FALSE(plant::FaultFromString("laser_melted", &f));
}

void WriteScene(const std::string& path, const std::string& text) {
  testing::WriteText(path, text);
}

// The scene's InputError mentions every one of `parts`.
template <typename F>
void ExpectInputError(F&& f, const std::string& where, const std::string& what) {
  const std::string message = testing::InputErrorMessage(f);
  EXPECT_NE(message.find(where), std::string::npos) << message;
  EXPECT_NE(message.find(what), std::string::npos) << message;
}

// The plant's axes move as the controller profiles them unless the scene
// gives other limits; slower axes make the cycles longer (the gantry moves
// between the fruit) and leave the cuts as they were (the same draws).
TEST(SceneInput, AxisLimitsDefaultToTheControllersAndAScenesOwnAreUsed) {
  const std::string dir = testing::ScratchDir("scene_axes").string();
  const std::string rest =
      "cut_time:\n  reference_s: 2.88\n  reference_spot_diameter_mm: 0.9\n  "
      "reference_stem_diameter_mm: 2.24\n"
      "fruit:\n  - {x_mm: 40, y_mm: 150, z_bottom_mm: 180, z_top_mm: 218, stem_diameter_mm: 2.2}\n";
  WriteScene(dir + "/default.yaml", "params: p.json\n" + rest);
  WriteScene(dir + "/own.yaml",
             "params: p.json\ngantry:\n  max_speed_mm_s: [100, 90, 80]\n"
             "  max_accel_mm_s2: [700, 600, 500]\n" +
                 rest);
  const Scene defaults = LoadScene(dir + "/default.yaml"), own = LoadScene(dir + "/own.yaml");
  const float speed[3] = {100, 90, 80}, accel[3] = {700, 600, 500};
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(defaults.plant.axes[a].max_speed_mm_s, controller::config::kGantryMaxSpeedMmS[a]);
    EXPECT_EQ(defaults.plant.axes[a].max_accel_mm_s2, controller::config::kGantryMaxAccelMmS2[a]);
    EXPECT_EQ(own.plant.axes[a].max_speed_mm_s, speed[a]);
    EXPECT_EQ(own.plant.axes[a].max_accel_mm_s2, accel[a]);
  }
  Scene shipped = LoadScene(kScene), slow = shipped;
  for (auto& axis : slow.plant.axes) axis = {axis.max_speed_mm_s / 2, axis.max_accel_mm_s2 / 2};
  const SimResult fast_run = Simulate(shipped, Baseline(shipped));
  const SimResult slow_run = Simulate(slow, Baseline(slow));
  EXPECT_EQ(slow_run.harvest.harvested, fast_run.harvest.harvested);
  EXPECT_GT(slow_run.mean_cycle_s, fast_run.mean_cycle_s + 0.1);
  EXPECT_EQ(slow_run.drawn_cut_s, fast_run.drawn_cut_s);
}

TEST(SceneInput, ErrorsNameTheFileLineAndKey) {
  const std::string dir = testing::ScratchDir("scene").string();
  const std::string base =
      "params: p.json\n"
      "gantry:\n  max_speed_mm_s: [250, 250, 200]\n  max_accel_mm_s2: [1500, 1500, 1200]\n"
      "cut_time:\n  reference_s: 2.88\n  reference_spot_diameter_mm: 0.9\n  "
      "reference_stem_diameter_mm: 2.24\n";
  const std::string fruit =
      "fruit:\n  - {x_mm: 40, y_mm: 150, z_bottom_mm: 180, z_top_mm: 218, stem_diameter_mm: 2.2}\n";
  WriteScene(dir + "/ok.yaml", base + fruit);
  EXPECT_EQ(LoadScene(dir + "/ok.yaml").fruit.size(), 1u);

  WriteScene(dir + "/speed.yaml",
             "params: p.json\ngantry:\n  max_speed_mm_s: [250, -1, 200]\n"
             "  max_accel_mm_s2: [1500, 1500, 1200]\n" +
                 base.substr(base.find("cut_time")) + fruit);
  ExpectInputError([&] { LoadScene(dir + "/speed.yaml"); }, "speed.yaml:3", "max_speed_mm_s[1]");

  WriteScene(dir + "/upside.yaml", base +
                                       "fruit:\n  - {x_mm: 40, y_mm: 150, z_bottom_mm: 230, "
                                       "z_top_mm: 218, stem_diameter_mm: 2.2}\n");
  ExpectInputError([&] { LoadScene(dir + "/upside.yaml"); }, "upside.yaml:10",
                   "z_top_mm above z_bottom_mm");

  WriteScene(dir + "/typo.yaml", base + fruit + "seeed: 3\n");
  ExpectInputError([&] { LoadScene(dir + "/typo.yaml"); }, "typo.yaml:11", "seeed");

  // A fruit the gantry cannot reach: refused, not silently skipped.
  const std::string far = base +
                          "fruit:\n  - {x_mm: 600, y_mm: 150, z_bottom_mm: 180, z_top_mm: 218, "
                          "stem_diameter_mm: 2.2}\n";
  WriteScene(dir + "/far.yaml", far);
  WriteScene(dir + "/p.json",
             testing::ReadText(testing::SourcePath("data/sim/paper_demo_params.json")));
  const Scene far_scene = LoadScene(dir + "/far.yaml");
  ExpectInputError([&] { Simulate(far_scene, Baseline(far_scene)); }, "far.yaml",
                   "fruit[0]: its cycle would leave");

  WriteScene(dir + "/nofruit.yaml", base);
  ExpectInputError([&] { LoadScene(dir + "/nofruit.yaml"); }, "nofruit.yaml", "missing 'fruit'");

  WriteScene(dir + "/stem.yaml",
             base + "plant:\n  cut_clearance_mm: 8\n  stem_length_mm: 6\n" + fruit);
  ExpectInputError([&] { LoadScene(dir + "/stem.yaml"); }, "stem.yaml:11",
                   "stem_length_mm must exceed");
  WriteScene(dir + "/capture.yaml", base + "plant:\n  trapper_capture_mm: -2\n" + fruit);
  ExpectInputError([&] { LoadScene(dir + "/capture.yaml"); }, "capture.yaml:10",
                   "trapper_capture_mm");
}

// A C_p curve written in the scene and the same curve read from a tune
// result give the cut times the documented rule gives: t(D) = t_ref ·
// C_p(D_ref) / C_p(D), with the lognormal c* · exp(−ln²(D/d*) / 2s²) written
// out here by hand.
TEST(SceneInput, ACurveInTheSceneOrInATuneResultScalesTheCutTime) {
  const std::string dir = testing::ScratchDir("scene_curve").string();
  const std::string head =
      "params: p.json\n"
      "cut_time:\n  reference_s: 2.88\n  reference_spot_diameter_mm: 0.9\n  "
      "reference_stem_diameter_mm: 2.24\n";
  const std::string fruit =
      "fruit:\n  - {x_mm: 40, y_mm: 150, z_bottom_mm: 180, z_top_mm: 218, stem_diameter_mm: 2.2}\n";
  WriteScene(dir + "/inline.yaml",
             head + "  curve: {model: lognormal, params: [2.0, 0.8, 0.5]}\n" + fruit);
  testing::WriteText(dir + "/tuned.json",
                     R"({"curve": {"model": "lognormal", "params": [2.0, 0.8, 0.5]}})");
  WriteScene(dir + "/file.yaml", head + "  curve: tuned.json\n" + fruit);
  const Scene inline_scene = LoadScene(dir + "/inline.yaml");
  const Scene file_scene = LoadScene(dir + "/file.yaml");
  EXPECT_TRUE(inline_scene.cut_time.curve_path.empty());
  const auto cp = [](double d) {
    const double u = std::log(d / 0.8);
    return 2.0 * std::exp(-u * u / (2 * 0.5 * 0.5));
  };
  for (double spot : {0.3, 0.6, 0.9, 1.4}) {
    for (double stem : {1.8, 2.24, 2.6}) {
      const double want = 2.88 * (stem / 2.24) * (stem / 2.24) * cp(0.9) / cp(spot);
      EXPECT_NEAR(inline_scene.cut_time.MedianS(stem, spot), want, 1e-12 * want) << spot;
      EXPECT_NEAR(file_scene.cut_time.MedianS(stem, spot), want, 1e-12 * want) << spot;
    }
  }

  const auto bad = [&](const std::string& name, const std::string& curve, const std::string& line,
                       const std::string& what) {
    WriteScene(dir + "/" + name, head + curve + fruit);
    ExpectInputError([&] { LoadScene(dir + "/" + name); }, name + line, what);
  };
  bad("unknown.yaml", "  curve: {model: cubic, params: [1, 2]}\n", ":6",
      "unknown C_p model 'cubic' (expected one of lognormal");
  bad("count.yaml", "  curve: {model: lognormal, params: [2.0, 0.8]}\n", ":6",
      "curve.params has 2 values, model 'lognormal' takes 3");
  bad("nan.yaml", "  curve: {model: lognormal, params: [2.0, .nan, 0.5]}\n", ":6",
      "cut_time.curve.params[1]");
  bad("missing.yaml", "  curve: {model: lognormal}\n", ":6", "missing 'cut_time.curve.params'");
  bad("extra.yaml", "  curve: {model: lognormal, params: [2.0, 0.8, 0.5], d_star: 1}\n", ":6",
      "d_star");
  bad("nofile.yaml", "  curve: absent.json\n", ":6", "cannot read");
}

// The shipped scene writes the paper fit's curve out (so the firmware build
// reads no output); this holds it to the fit that `stemcut run` ships, within
// 0.1%: a refit that moves it further means the scene is to be updated.
TEST(SceneInput, TheShippedScenesCurveIsThePaperFit) {
  const Scene shipped = LoadScene(kScene);
  const nlohmann::json tuned =
      nlohmann::json::parse(testing::ReadText(testing::SourcePath("fits/paper/tuned.json")));
  ASSERT_NE(shipped.cut_time.model, nullptr);
  EXPECT_EQ(std::string(shipped.cut_time.model->name), tuned["curve"]["model"].get<std::string>());
  const auto fit = tuned["curve"]["params"].get<std::vector<double>>();
  ASSERT_EQ(shipped.cut_time.curve_params.size(), fit.size());
  for (size_t i = 0; i < fit.size(); ++i)
    EXPECT_NEAR(shipped.cut_time.curve_params[i], fit[i], 1e-3 * std::abs(fit[i])) << i;
}

// The targets the controller is sent are not the truth: the plant cuts a
// stem where the scene's fruit hangs. The physical rule: the stem rises
// straight from the fruit's top; the groove catches it within 12.5 mm across
// the row (half the paper's 25 mm groove), 3 mm along the approach, and
// from 5 mm (the calyx) to 60 mm (the stem) above the fruit's top.
std::vector<controller::Target> SceneTargets(const Scene& scene) {
  std::vector<controller::Target> t;
  for (const SceneFruit& f : scene.fruit) t.push_back(f.target);
  return t;
}

TEST(SimTargets, LocalizationSizedErrorsInAnyOrderStillHarvestEveryFruit) {
  const Scene scene = LoadScene(kScene);
  SimOptions o = Baseline(scene);
  // Localization's errors (BENCHMARKS.md): the top 3-4 mm low where the
  // calyx hides it, a mm across the row, less in depth; sent in ascending y
  // as `stemcut localize` orders them, here simply reversed.
  std::vector<controller::Target> targets = SceneTargets(scene);
  for (size_t i = 0; i < targets.size(); ++i) {
    targets[i].x_mm += i % 2 ? 1.5f : -1.5f;
    targets[i].y_mm += 0.5f;
    targets[i].z_top_mm -= 4.0f;
    targets[i].z_bottom_mm += 1.0f;
  }
  std::reverse(targets.begin(), targets.end());
  o.targets = targets;
  o.targets_label = "reversed";
  const SimResult r = Simulate(scene, o);
  EXPECT_TRUE(r.invariants_held) << r.violation;
  EXPECT_EQ(r.harvest.harvested, 11u);
  EXPECT_EQ(r.harvest.final_state, controller::State::kIdle);
  EXPECT_FALSE(r.harvest.laser_on_at_end);
  EXPECT_EQ(r.harvest.stray_laser_s, 0.0f);
  ASSERT_EQ(r.harvest.cycles, 11u);
  for (uint32_t c = 0; c < r.harvest.cycles; ++c) {
    const plant::CycleRecord& rec = r.harvest.records[c];
    // Target c is fruit 10 - c: that stem, and no other, parted in its cycle.
    EXPECT_EQ(rec.fruit, static_cast<int32_t>(10 - c)) << "cycle " << c + 1;
    EXPECT_NEAR(rec.cut_s, r.drawn_cut_s[10 - c], 0.002) << "cycle " << c + 1;
  }
  // The table is per fruit and names the target that cut it.
  const std::string csv = ToCsv(CycleTable(r));
  EXPECT_NE(csv.find("fruit,target,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n1,11,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n11,1,"), std::string::npos) << csv;
}

TEST(SimTargets, ATargetThatMissesItsStemCutsNothingAndEndsInTheOnTimeAlarm) {
  const Scene scene = LoadScene(kScene);
  // Fruit 3 (x 115 mm; neighbours at 78 and 152 mm): 15 mm across the row
  // misses its stem and is 22 mm from the next one.
  SimOptions o = Baseline(scene);
  o.targets = SceneTargets(scene);
  o.targets[2].x_mm += 15.0f;
  o.targets_label = "shifted";
  const SimResult r = Simulate(scene, o);
  EXPECT_TRUE(r.invariants_held)
      << r.violation;  // the laser was on at the loaded target's cut pose
  EXPECT_EQ(r.harvest.final_alarm, controller::Alarm::kCutTimeout);
  EXPECT_EQ(r.harvest.harvested, 2u);
  EXPECT_FALSE(r.harvest.laser_on_at_end);
  ASSERT_EQ(r.harvest.cycles, 3u);
  EXPECT_FALSE(r.harvest.records[2].cut);
  EXPECT_EQ(r.harvest.records[2].fruit, -1);
  // The whole on-time limit went into the empty groove.
  // (float sums of 1 ms ticks: 5 ms short over 30 s)
  EXPECT_NEAR(r.harvest.stray_laser_s, o.params.laser_on_time_limit_s, 0.01);
  EXPECT_NE(ToCsv(CycleTable(r)).find("\n3,,"), std::string::npos);
}

TEST(SimTargets, TheGrooveMustBeAboveTheCalyxAndOnTheStem) {
  const Scene scene = LoadScene(kScene);
  // The groove stands approach_above_mm (20) over the target's top. A top
  // 14 mm low puts it 6 mm over the fruit: on the stem. 16 mm low: 4 mm,
  // in the calyx, nothing caught. 39 mm high: 59 mm over the fruit, still
  // on the 60 mm stem; 41 mm high: above the stem's end.
  SimOptions o = Baseline(scene);
  ASSERT_EQ(o.params.approach_above_mm, 20.0f);
  for (const auto& [dz, caught] : {std::pair{-14.0f, true}, std::pair{-16.0f, false},
                                   std::pair{39.0f, true}, std::pair{41.0f, false}}) {
    o.targets = SceneTargets(scene);
    o.targets.resize(1);
    o.targets[0].z_top_mm += dz;
    o.targets[0].z_bottom_mm = std::min(o.targets[0].z_bottom_mm, o.targets[0].z_top_mm);
    o.targets_label = "dz";
    const SimResult r = Simulate(scene, o);
    EXPECT_TRUE(r.invariants_held) << r.violation;
    EXPECT_EQ(r.harvest.harvested, caught ? 1u : 0u) << "top off by " << dz << " mm";
    EXPECT_EQ(r.harvest.records[0].fruit, caught ? 0 : -1) << "top off by " << dz << " mm";
    EXPECT_FALSE(r.harvest.laser_on_at_end);
  }
}

}  // namespace
}  // namespace stemcut::sim
