#include <fmt/format.h>

#include <ostream>

#include "common.h"
#include "stemcut/cli/commands.h"
#include "stemcut/core/error.h"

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

int SynthMain(std::vector<std::string> args, Context& ctx) {
  SynthStudyCommandOptions options;
  std::string experiment = ToString(options.study.experiment);
  CLI::App app("Generate synthetic, seeded trial data with a known ground truth.", "synth");
  app.require_subcommand(1);
  CLI::App* study = app.add_subcommand(
      "study",
      "Per-trial study from a ground-truth C_p(D) curve (10 trials per setting by default)");
  study
      ->add_option("--curve", options.curve,
                   "Ground truth MODEL:param=value,... e.g. "
                   "lognormal:c_star_mm2_s=1.6,d_star_mm=0.85,s=0.7")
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
  if (int rc = ParseArgs(app, std::move(args), ctx); rc >= 0) return rc;
  FromString(experiment, &options.study.experiment);
  return RunSynthStudy(options, ctx);
}

}  // namespace stemcut::cli
