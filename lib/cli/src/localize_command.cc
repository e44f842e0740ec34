// stemcut localize, stemcut localize-accuracy and stemcut synth scene.
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "common.h"
#include "stemcut/cli/commands.h"
#include "stemcut/core/atomic_file.h"
#include "stemcut/core/error.h"
#include "stemcut/core/yaml_input.h"
#include "stemcut/localize/targets.h"
#include "stemcut/paramio/param_files.h"
#include "stemcut/sim/scene.h"

namespace stemcut::cli {

namespace fs = std::filesystem;

bool LocalizeCommandOptions::Validate(std::string* error) const {
  if (cameras.empty()) {
    *error = "give the camera files (CAM1 CAM2)";
    return false;
  }
  if (rig.empty()) {
    *error = "--rig: the rig file is required";
    return false;
  }
  if (jobs < 1) {
    *error = "-j: expected at least 1";
    return false;
  }
  return scene.Validate(error);
}

namespace {

// The parameter set: --params, else the template scene's tuned_params, else
// its params; with no template scene at hand, the schema's defaults.
params::ParamSet LocalizeParams(const LocalizeCommandOptions& o, std::string* label) {
  std::string path = o.params;
  if (path.empty() && !fs::exists(o.scene.template_scene)) {
    *label = "the schema's defaults";
    return params::Defaults();
  }
  if (path.empty()) {
    const YAML::Node tpl = LoadYamlMap(o.scene.template_scene);
    const fs::path dir = fs::path(o.scene.template_scene).parent_path();
    for (const char* key : {"tuned_params", "params"}) {
      if (!tpl[key]) continue;
      const std::string p =
          (dir / YamlAs<std::string>(o.scene.template_scene, tpl[key], key, "a path"))
              .lexically_normal()
              .string();
      if (key == std::string("params") || fs::exists(p)) {
        path = p;
        break;
      }
    }
    if (path.empty()) throw InputError(InFile(o.scene.template_scene), "names no params");
  }
  *label = path;
  return paramio::ReadParamFile(path);
}

std::string TextReport(const localize::LocalizeResult& r, const std::string& params_label) {
  std::string out;
  for (const auto& c : r.cameras) {
    out += fmt::format(
        "{} ({}): {} {}, {} with a measurement; palette {} points, reference RGB ({:.1f}, {:.1f}, "
        "{:.1f}); {} red points\n",
        c.name, c.source, c.points, c.organised_pass ? "pixels" : "points", c.valid,
        c.palette_points, c.palette_rgb[0], c.palette_rgb[1], c.palette_rgb[2], c.red_points);
  }
  out += fmt::format(
      "{} fruit from {} red points ({} groups below {} points, {} above {} dropped); {} targets "
      "for the controller (parameters {}: approach {} mm below, {} mm above)\n\n",
      r.clusters.size(), r.red_points, r.dropped_small, r.config.cluster_min_points,
      r.dropped_large, r.config.cluster_max_points, r.targets.size(), params_label,
      r.params.approach_below_mm, r.params.approach_above_mm);
  out += ToMarkdown(localize::ClusterTable(r), 5) + "\n";  // warnings go to stderr
  return out;
}

}  // namespace

int RunLocalize(const LocalizeCommandOptions& options, Context& ctx) {
  return Guarded("localize", ctx, [&] {
    std::string error;
    if (!options.Validate(&error)) throw InputError(error);
    const localize::Rig rig = localize::ReadRig(options.rig);
    const localize::LocalizeConfig config = options.config.empty()
                                                ? localize::LocalizeConfig{}
                                                : localize::ReadLocalizeConfig(options.config);
    localize::LocalizeOptions lo;
    lo.jobs = options.jobs;
    std::string params_label;
    lo.params = LocalizeParams(options, &params_label);
    std::vector<localize::CameraData> cameras;
    for (const auto& path : options.cameras) cameras.push_back(localize::ReadCamera(path));
    const localize::LocalizeResult r = localize::Localize(cameras, rig, config, lo);
    for (const auto& w : r.warnings) ctx.err << "stemcut localize: warning: " << w << "\n";
    std::string scene_text;
    if (!options.scene_out.empty()) {
      if (r.targets.empty())
        throw InputError("--scene-out: no targets, and a harvest scene needs at least one fruit");
      scene_text = localize::SimSceneYaml(r.targets, options.scene_out, options.scene);
    }
    std::string content;
    if (options.format == OutputFormat::kJson)
      content = localize::LocalizeJson(r);
    else if (options.format == OutputFormat::kCsv)
      content = ToCsv(localize::ClusterTable(r));
    else
      content = TextReport(r, params_label);
    if (!options.targets_out.empty()) localize::WriteTargetsCsv(options.targets_out, r.targets);
    if (!scene_text.empty()) WriteFileAtomic(options.scene_out, scene_text);
    Emit(content, options.output, ctx);
    return kExitOk;
  });
}

int LocalizeMain(std::vector<std::string> args, Context& ctx) {
  LocalizeCommandOptions options;
  CLI::App app(
      "Find the fruit in two RGB-D cameras' data (the paper's Algorithms 1-2): each camera to the "
      "base frame, the workspace and palette windows, the palette's colour as the reference, the "
      "red points, Euclidean clusters, and the targets for the controller (gantry frame, mm).",
      "localize");
  app.add_option("CAM", options.cameras,
                 "Camera files in the rig's order: .ply, .pcd, or an RGB-D .yaml")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--rig", options.rig,
                 "Rig file: each camera's base_from_camera and gantry_from_base")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--config", options.config,
                 "Localization settings YAML (windows, thresholds, clustering)")
      ->check(CLI::ExistingFile);
  app.add_option("--params", options.params,
                 "Parameter set for the approach offsets and the travel check (default: the "
                 "template scene's tuned_params, else its params; the schema's defaults when there "
                 "is no template scene)")
      ->check(CLI::ExistingFile);
  app.add_option("--targets-out", options.targets_out,
                 "Write the controller's targets CSV here (atomically)");
  app.add_option("--scene-out", options.scene_out,
                 "Write a harvest scene for `stemcut sim` here (atomically)");
  CLI::Option* scene_template =
      app.add_option("--scene-template", options.scene.template_scene,
                     "Scene the harvest scene takes its machine sections and parameter files from "
                     "(default: the shipped data/sim/scene.yaml)");
  app.add_option("--stem-diameter", options.scene.stem_diameter_mm,
                 "Stem diameter of every fruit in the scene, mm")
      ->default_val(options.scene.stem_diameter_mm);
  app.add_option("-j,--jobs", options.jobs, "Threads (cameras in parallel, clustering in slabs)")
      ->default_val(1);
  AddFormatOption(
      app, &options.format,
      {OutputFormat::kText, OutputFormat::kMd, OutputFormat::kJson, OutputFormat::kCsv});
  app.add_option("-o,--output", options.output, "Write here instead of stdout (atomically)");
  if (int rc = ParseArgs(app, std::move(args), ctx); rc >= 0) return rc;
  if (scene_template->count() == 0)
    options.scene.template_scene = ShippedFile(options.scene.template_scene);
  return RunLocalize(options, ctx);
}

// ------------------------------------------------------------ accuracy

bool LocalizeAccuracyCommandOptions::Validate(std::string* error) const {
  if (scenes.empty()) {
    *error = "give scene directories, or suite directories holding them";
    return false;
  }
  if (!(gate_mm > 0.0)) {
    *error = "--gate: expected a positive distance in mm";
    return false;
  }
  if (jobs < 1) {
    *error = "-j: expected at least 1";
    return false;
  }
  return true;
}

namespace {

// The scene directories: each given directory with a truth.json, or its
// subdirectories that have one, sorted.
std::vector<fs::path> SceneDirs(const std::vector<std::string>& given) {
  std::vector<fs::path> out;
  for (const auto& g : given) {
    const fs::path dir(g);
    if (!fs::is_directory(dir)) throw InputError(InFile(g), "not a directory");
    if (fs::exists(dir / "truth.json")) {
      out.push_back(dir);
      continue;
    }
    std::vector<fs::path> sub;
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.is_directory() && fs::exists(e.path() / "truth.json")) sub.push_back(e.path());
    }
    if (sub.empty()) throw InputError(InFile(g), "no truth.json here or in its subdirectories");
    std::sort(sub.begin(), sub.end());
    out.insert(out.end(), sub.begin(), sub.end());
  }
  return out;
}

// A rig camera's file in a scene directory: <name>.yaml, .ply or .pcd.
std::string CameraFile(const fs::path& dir, const std::string& name) {
  for (const char* ext : {".yaml", ".ply", ".pcd"}) {
    const fs::path p = dir / (name + ext);
    if (fs::exists(p)) return p.string();
  }
  throw InputError(InFile((dir / name).string()), "no camera file " + name + ".yaml, .ply or .pcd");
}

}  // namespace

int RunLocalizeAccuracy(const LocalizeAccuracyCommandOptions& options, Context& ctx,
                        std::vector<localize::AccuracySummary>* summaries) {
  return Guarded("localize-accuracy", ctx, [&] {
    std::string error;
    if (!options.Validate(&error)) throw InputError(error);
    const localize::LocalizeConfig config = options.config.empty()
                                                ? localize::LocalizeConfig{}
                                                : localize::ReadLocalizeConfig(options.config);
    localize::LocalizeOptions lo;
    lo.jobs = options.jobs;
    std::vector<localize::SceneScore> scores;
    nlohmann::ordered_json per_scene = nlohmann::ordered_json::array();
    for (const fs::path& dir : SceneDirs(options.scenes)) {
      const localize::Rig rig = localize::ReadRig((dir / "rig.yaml").string());
      const localize::SceneTruth truth = localize::ReadTruth((dir / "truth.json").string());
      std::vector<localize::CameraData> cameras;
      for (const auto& c : rig.cameras)
        cameras.push_back(localize::ReadCamera(CameraFile(dir, c.name)));
      const localize::LocalizeResult r = localize::Localize(cameras, rig, config, lo);
      localize::SceneScore s = localize::ScoreScene(truth, r, options.gate_mm);
      s.name = dir.filename().string();
      const double worst = s.centre_error_mm.empty() ? 0.0
                                                     : *std::max_element(s.centre_error_mm.begin(),
                                                                         s.centre_error_mm.end());
      per_scene.push_back({{"scene", s.name},
                           {"lighting", s.lighting},
                           {"ripe", s.ripe},
                           {"clusters", s.clusters},
                           {"true_positives", s.true_positives},
                           {"false_positives", s.false_positives},
                           {"false_negatives", s.false_negatives},
                           {"centre_error_max_mm", worst}});
      if (s.false_positives || s.false_negatives) {
        ctx.err << fmt::format(
            "stemcut localize-accuracy: {}: {} ripe, {} clusters, {} missed, {} extra\n", s.name,
            s.ripe, s.clusters, s.false_negatives, s.false_positives);
      }
      scores.push_back(std::move(s));
    }
    const std::vector<localize::AccuracySummary> sums = localize::Summarize(scores);
    if (summaries) *summaries = sums;
    const OutputTable table = localize::AccuracyTable(sums);
    std::string content;
    if (options.format == OutputFormat::kJson) {
      nlohmann::ordered_json j;
      j["schema"] = "stemcut.localize_accuracy/1";
      j["gate_mm"] = options.gate_mm;
      j["summary"] = ToJsonRows(table);
      j["scenes"] = per_scene;
      content = j.dump(2) + "\n";
    } else if (options.format == OutputFormat::kCsv) {
      content = ToCsv(table);
    } else {
      content = ToMarkdown(table, 4);
    }
    Emit(content, options.output, ctx);
    const localize::AccuracySummary& all = sums.back();
    const bool met = all.recall >= 0.95 && all.precision >= 0.95 && all.centre_error_max_mm <= 5.0;
    ctx.err << fmt::format(
        "stemcut localize-accuracy: {} scenes, recall {:.3f}, precision {:.3f}, centre error mean "
        "{:.2f} mm, max {:.2f} mm: targets (≥ 0.95, ≥ 0.95, ≤ 5 mm) {}\n",
        all.scenes, all.recall, all.precision, all.centre_error_mean_mm, all.centre_error_max_mm,
        met ? "met" : "NOT met");
    return options.strict && !met ? kExitInternal : kExitOk;
  });
}

int LocalizeAccuracyMain(std::vector<std::string> args, Context& ctx) {
  LocalizeAccuracyCommandOptions options;
  CLI::App app(
      "Accuracy of `stemcut localize` on synthetic scenes with known truth (`stemcut synth "
      "scene`): recall and precision of ripe fruit and the centre error, per lighting preset and "
      "overall.",
      "localize-accuracy");
  app.add_option("SCENE_DIR", options.scenes,
                 "Scene directories, or suite directories holding them")
      ->required()
      ->check(CLI::ExistingDirectory);
  app.add_option("--config", options.config, "Localization settings YAML")
      ->check(CLI::ExistingFile);
  app.add_option("--gate", options.gate_mm, "Largest centre distance of a match, mm")
      ->default_val(15.0);
  app.add_option("-j,--jobs", options.jobs, "Threads per localization")->default_val(1);
  app.add_flag(
      "--strict", options.strict,
      "Exit 1 when recall or precision is below 0.95 or the largest centre error above 5 mm");
  AddFormatOption(app, &options.format,
                  {OutputFormat::kMd, OutputFormat::kCsv, OutputFormat::kJson});
  app.add_option("-o,--output", options.output, "Write here instead of stdout (atomically)");
  if (int rc = ParseArgs(app, std::move(args), ctx); rc >= 0) return rc;
  return RunLocalizeAccuracy(options, ctx);
}

// ------------------------------------------------------------ synth scene

bool SynthSceneCommandOptions::Validate(std::string* error) const {
  if (out_dir.empty() == suite_dir.empty()) {
    *error = "give either an output directory or --suite DIR";
    return false;
  }
  if (!suite_dir.empty() && (suite_scenes < 1 || suite_scenes > 1000)) {
    *error = "--scenes: expected 1 to 1000";
    return false;
  }
  if (ripe < 0 || unripe < 0 || ripe + unripe > 16) {
    *error = "--ripe, --unripe: expected counts ≥ 0, 16 fruit at most along the row";
    return false;
  }
  static const char* kFormats[] = {"png", "ply", "ply-ascii", "pcd", "pcd-ascii"};
  if (std::find(std::begin(kFormats), std::end(kFormats), camera_format) == std::end(kFormats)) {
    *error = "--camera-format: expected png, ply, ply-ascii, pcd or pcd-ascii";
    return false;
  }
  return scene.Validate(error);
}

namespace {

void WriteScene(const std::string& dir, const synth::RgbdSceneOptions& scene,
                const localize::Rig& rig, const std::string& format, Context& ctx) {
  const synth::RenderedScene rendered = synth::RenderRgbdScene(scene, rig);
  fs::create_directories(dir);
  for (size_t k = 0; k < rendered.frames.size(); ++k) {
    localize::RgbdFrame frame = rendered.frames[k];
    const std::string& name = rig.cameras[k].name;
    if (format == "png") {
      localize::WriteRgbd(frame, dir, name);
      continue;
    }
    localize::PointCloud cloud = localize::FrameToCloud(frame);
    const std::string file =
        (fs::path(dir) / (name + (format.rfind("ply", 0) == 0 ? ".ply" : ".pcd"))).string();
    if (format == "ply" || format == "ply-ascii") {
      WriteFileAtomic(file, localize::PlyBytes(
                                cloud, format == "ply" ? localize::PlyEncoding::kBinaryLittleEndian
                                                       : localize::PlyEncoding::kAscii));
    } else {
      WriteFileAtomic(file,
                      localize::PcdBytes(cloud, format == "pcd" ? localize::PcdEncoding::kBinary
                                                                : localize::PcdEncoding::kAscii));
    }
  }
  WriteFileAtomic(fs::path(dir) / "rig.yaml", localize::RigYaml(rig));
  WriteFileAtomic(fs::path(dir) / "truth.json", localize::TruthJson(rendered.truth));
  size_t ripe = 0;
  for (const auto& f : scene.fruit) ripe += f.ripe;
  ctx.err << fmt::format("stemcut synth scene: {} ({} ripe, {} unripe, {}, {}×{}, seed {})\n", dir,
                         ripe, scene.fruit.size() - ripe, synth::Preset(scene.lighting).name,
                         scene.width, scene.height, scene.seed);
}

}  // namespace

int RunSynthScene(const SynthSceneCommandOptions& options, Context& ctx) {
  return Guarded("synth scene", ctx, [&] {
    std::string error;
    if (!options.Validate(&error)) throw InputError(error);
    const localize::Rig rig =
        options.rig.empty() ? synth::DefaultRig() : localize::ReadRig(options.rig);
    if (!options.suite_dir.empty()) {
      for (const auto& e : synth::StandardSceneSuite(options.suite_scenes, options.scene.seed,
                                                     options.scene.width, options.scene.height)) {
        WriteScene((fs::path(options.suite_dir) / e.name).string(), e.options, rig,
                   options.camera_format, ctx);
      }
      return kExitOk;
    }
    synth::RgbdSceneOptions scene = options.scene;
    if (!options.from_sim.empty()) {
      const sim::Scene s = sim::LoadScene(options.from_sim);
      std::vector<controller::Target> targets;
      for (const auto& f : s.fruit) targets.push_back(f.target);
      scene.fruit = synth::FruitAtTargets(targets, rig);
    } else {
      scene.fruit = synth::RandomFruitRow(scene.seed, options.ripe, options.unripe);
      const size_t wanted = static_cast<size_t>(options.ripe + options.unripe);
      if (scene.fruit.size() < wanted) {
        throw InputError(fmt::format("only {} of {} fruit fit along the row at least 10 mm apart",
                                     scene.fruit.size(), wanted));
      }
    }
    WriteScene(options.out_dir, scene, rig, options.camera_format, ctx);
    return kExitOk;
  });
}

int SynthSceneMain(std::vector<std::string> args, Context& ctx) {
  SynthSceneCommandOptions options;
  synth::RgbdSceneOptions& s = options.scene;
  std::string lighting = synth::Preset(s.lighting).name, size;
  CLI::App app(
      "Render a two-camera RGB-D scene of strawberries with a known truth (D415-like colour and "
      "depth, the calibration palette on the lever, a lighting preset): per camera <name>.yaml + "
      "colour and depth PNGs (or a PLY/PCD cloud), rig.yaml and truth.json.",
      "synth scene");
  app.add_option("OUT_DIR", options.out_dir, "Directory of the scene");
  app.add_option("--suite", options.suite_dir,
                 "Write the standard accuracy suite into this directory instead");
  app.add_option("--scenes", options.suite_scenes,
                 "Scenes in the suite (cycling the lighting presets)")
      ->default_val(30);
  app.add_option("--lighting", lighting, "Lighting preset: " + synth::LightingNames())
      ->check(CLI::IsMember({"low_indoor", "medium_indoor", "indirect_sun"}));
  app.add_option("--ripe", options.ripe, "Ripe fruit in a random row")->default_val(6);
  app.add_option("--unripe", options.unripe, "Unripe fruit in a random row")->default_val(2);
  app.add_option("--from-sim", options.from_sim,
                 "Fruit where this sim scene's fruit are (e.g. data/sim/scene.yaml)")
      ->check(CLI::ExistingFile);
  app.add_option("--rig", options.rig, "Rig file (default: the synthetic default rig)")
      ->check(CLI::ExistingFile);
  app.add_option("--size", size, "Frame size WxH (default 1280x720, the D415's colour stream)");
  app.add_option("--camera-format", options.camera_format,
                 "png (RGB-D pairs), ply, ply-ascii, pcd or pcd-ascii")
      ->default_val("png");
  app.add_option("--seed", s.seed, "Random seed")->default_val(1);
  if (int rc = ParseArgs(app, std::move(args), ctx); rc >= 0) return rc;
  s.lighting = synth::FindLighting(lighting)->lighting;
  if (!size.empty()) {
    int w = 0, h = 0;
    char x = 0;
    if (std::sscanf(size.c_str(), "%d%c%d", &w, &x, &h) != 3 || x != 'x') {
      ctx.err << "stemcut synth scene: error: --size expects WxH, got '" << size << "'\n";
      return kExitBadInput;
    }
    s.width = w, s.height = h;
  }
  return RunSynthScene(options, ctx);
}

}  // namespace stemcut::cli
