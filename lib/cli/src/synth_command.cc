#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <ostream>

#include "common.h"
#include "stemcut/cli/commands.h"
#include "stemcut/core/atomic_file.h"
#include "stemcut/core/error.h"
#include "stemcut/core/json_input.h"

namespace stemcut::cli {

int RunSynthStudy(const SynthStudyCommandOptions& options, Context& ctx) {
  return Guarded("synth study", ctx, [&] {
    const synth::TrueCurve truth = synth::ParseTrueCurve(options.curve);
    std::string error;
    if (!options.study.Validate(&error)) throw InputError(error);
    const auto trials = synth::GenerateStudy(truth, options.study);
    Emit(synth::StudyToCsv(trials, truth, options.study), options.output, ctx);
    ctx.err << fmt::format("stemcut synth study: {} trials, truth {}\n", trials.size(),
                           truth.ToString());
    return kExitOk;
  });
}

int RunSynthVideo(const SynthVideoCommandOptions& options, Context& ctx) {
  return Guarded("synth video", ctx, [&] {
    if (options.output.empty() == options.suite_dir.empty()) {
      throw InputError("give either an output video file or --suite DIR");
    }
    std::vector<synth::SuiteEntry> entries;
    std::string dir;
    if (!options.suite_dir.empty()) {
      entries = synth::StandardSuite(options.video.seed);
      dir = options.suite_dir;
    } else {
      synth::TrialVideoOptions video = options.video;
      if (options.no_pierce) video.pierce_time_s.reset();
      const std::filesystem::path out(options.output);
      entries.push_back({out.filename().string(), video});
      dir = out.parent_path().string();
    }
    for (const auto& entry : entries) {
      const std::string path = (std::filesystem::path(dir) / entry.name).string();
      const synth::VideoTruth truth = synth::WriteTrialVideo(path, entry.options);
      WriteFileAtomic(video::TruthPathFor(path), DumpJson(truth.ToJson()) + "\n");
      ctx.err << fmt::format("stemcut synth video: {} ({})\n", path, truth.description);
    }
    return kExitOk;
  });
}

int SynthSceneMain(std::vector<std::string> args, Context& ctx);  // localize_command.cc

int SynthMain(std::vector<std::string> args, Context& ctx) {
  if (!args.empty() && args[0] == "scene")
    return SynthSceneMain({args.begin() + 1, args.end()}, ctx);
  SynthStudyCommandOptions options;
  std::string experiment = ToString(options.study.experiment);
  CLI::App app("Generate synthetic, seeded trial data with a known ground truth.", "synth");
  app.require_subcommand(1);
  app.add_subcommand(
      "scene",
      "Two-camera RGB-D strawberry scene with known fruit (see 'stemcut synth scene --help')");
  CLI::App* study = app.add_subcommand(
      "study",
      "Per-trial study from a ground-truth C_p(D) curve (10 trials per setting by default)");
  study
      ->add_option(
          "--curve", options.curve,
          "Ground truth MODEL:param=value,... e.g. lognormal:c_star_mm2_s=1.6,d_star_mm=0.85,s=0.7")
      ->required();
  study->add_option("--experiment", experiment, "Experiment of the trials")
      ->check(CLI::IsMember({"lateral_speed", "spot_coarse", "spot_fine", "harvest"}));
  study->add_option("--session", options.study.session, "Session name");
  study->add_option("--spots", options.study.spot_diameters_mm, "Spot diameters, mm")
      ->delimiter(',');
  study->add_option("--speeds", options.study.lateral_speeds_mm_s, "Lateral laser speeds, mm/s")
      ->delimiter(',');
  study->add_option("--trials", options.study.trials_per_setting, "Trials per setting");
  study->add_option("--noise", options.study.timing_noise,
                    "Sigma of ln(time) (multiplicative noise)");
  study->add_option("--stem-mean", options.study.stem_diameter_mean_mm, "Mean stem diameter, mm");
  study->add_option("--stem-sd", options.study.stem_diameter_sd_mm, "Stem diameter sd, mm");
  study->add_option("--stem-min", options.study.stem_diameter_min_mm, "Smallest stem diameter, mm");
  study->add_option("--stem-max", options.study.stem_diameter_max_mm, "Largest stem diameter, mm");
  study->add_option("--cut-k", options.study.cut_k,
                    "Cut-time factor k in t_c = k (pi phi_s^2/4) / C_p");
  study->add_flag("--outlier", options.study.outlier, "Add one outlying trial");
  study->add_option("--outlier-factor", options.study.outlier_factor,
                    "Time multiplier of the outlier");
  study->add_option("--seed", options.study.seed, "Random seed");
  study->add_option("--id-prefix", options.study.trial_id_prefix, "Prefix of trial ids");
  study->add_option("-o,--output", options.output,
                    "Write to this file (atomically) instead of stdout");
  SynthVideoCommandOptions video_options;
  synth::TrialVideoOptions& v = video_options.video;
  std::string codec = video::ToString(v.codec), size;
  double pierce = *v.pierce_time_s, cut = 0.0;
  CLI::App* vid = app.add_subcommand(
      "video", "Trial video with known event times, and its truth file <video>.truth.json");
  vid->add_option(
      "output", video_options.output,
      "Video to write (.mp4, .mkv or .avi), or an image sequence as a pattern such as "
      "frames/f_%05d.png (PNG frames, a timestamps.csv when --vfr, truth.json beside them)");
  vid->add_option(
      "--suite", video_options.suite_dir,
      "Write the standard suite (every case the timing must handle) into this directory");
  vid->add_option("--size", size, "Frame size WxH, pixels (default 384x216)");
  vid->add_option("--fps", v.fps, "Nominal frame rate");
  vid->add_option("--duration", v.duration_s, "Length, s");
  vid->add_option("--codec", codec, "h264 or mjpeg")->check(CLI::IsMember({"h264", "mjpeg"}));
  vid->add_flag("--vfr", v.vfr, "Variable frame rate with dropped frames");
  vid->add_option("--laser-on", v.laser_on_s, "Laser fires at, s");
  vid->add_option("--pierce-time", pierce, "Pierce time t_p after laser_on, s");
  vid->add_flag("--no-pierce", video_options.no_pierce, "The beam never emerges");
  vid->add_option("--cut-time", cut, "Cut trial: the fruit detaches t_c after laser_on, s");
  vid->add_option("--noise", v.noise_sigma, "Sensor noise sigma, 8-bit levels");
  vid->add_option("--flicker", v.flicker, "Mains flicker amplitude (fraction)");
  vid->add_option("--flicker-hz", v.flicker_hz, "Flicker frequency, Hz (100 or 120)");
  vid->add_option("--shake", v.shake_px, "Camera shake amplitude, pixels");
  vid->add_flag("--smoke", v.smoke, "Smoke rising from the spot");
  vid->add_flag("--exposure-dip", v.exposure_dip, "Auto-exposure dips after laser_on");
  vid->add_option("--seed", v.seed, "Random seed");
  if (int rc = ParseArgs(app, std::move(args), ctx); rc >= 0) return rc;
  if (app.got_subcommand(vid)) {
    video::FromString(codec, &v.codec);
    v.pierce_time_s = pierce;
    if (cut > 0.0) v.cut_time_s = cut;
    if (!size.empty()) {
      int w = 0, h = 0;
      char x = 0;
      if (std::sscanf(size.c_str(), "%d%c%d", &w, &x, &h) != 3 || x != 'x') {
        ctx.err << "stemcut synth video: error: --size expects WxH, got '" << size << "'\n";
        return kExitBadInput;
      }
      v.width = w;
      v.height = h;
    }
    return RunSynthVideo(video_options, ctx);
  }
  FromString(experiment, &options.study.experiment);
  return RunSynthStudy(options, ctx);
}

}  // namespace stemcut::cli
