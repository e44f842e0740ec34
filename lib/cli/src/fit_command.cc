#include <ostream>

#include "common.h"
#include "stemcut/core/json_input.h"
#include "stemcut/cli/commands.h"
#include "stemcut/core/error.h"
#include "stemcut/optimum/cp_report.h"
#include "stemcut/trials/table_reader.h"

namespace stemcut::cli {

bool FitCommandOptions::Validate(std::string* error) const {
  if (files.empty()) {
    *error = "no input tables given";
    return false;
  }
  if (format != OutputFormat::kText && format != OutputFormat::kJson) {
    *error = "--format must be text or json";
    return false;
  }
  return fit.Validate(error);
}

int RunFit(const FitCommandOptions& options, Context& ctx) {
  return Guarded("fit", ctx, [&] {
    std::string error;
    if (!options.Validate(&error)) throw InputError(error);
    ReadReport report;
    const TrialSet set = ReadTrialTables(options.files, &report);
    for (const auto& w : report.warnings) ctx.err << "stemcut fit: warning: " << w << "\n";
    const optimum::CpData data = optimum::CollectCpData(set, options.data);
    const optimum::CpFitResult result = optimum::FitCp(data, options.fit);
    for (const auto& w : result.warnings) ctx.err << "stemcut fit: warning: " << w << "\n";
    for (const auto& f : result.flags) ctx.err << "stemcut fit: flag: " << f.Text() << "\n";
    const std::string content =
        options.format == OutputFormat::kJson
            ? DumpJson(optimum::FitJson(result, options.fit, options.files)) + "\n"
            : optimum::FitText(result);
    Emit(content, options.output, ctx);
    if (!result.TopRanked()) {
      ctx.err << "stemcut fit: no model gave a usable fit (see the report for each model's "
                 "reason)\n";
      return kExitBadInput;
    }
    if (result.best.empty()) ctx.err << "stemcut fit: " << result.no_optimum_reason << "\n";
    return kExitOk;
  });
}

int FitMain(std::vector<std::string> args, Context& ctx) {
  FitCommandOptions options;
  options.format = OutputFormat::kText;
  std::string loss = "none";
  std::vector<std::string> experiments;
  CLI::App app(
      "Fit the stem pierce constant C_p against spot diameter, rank the models and locate the "
      "optimum spot diameter D* with covariance, bootstrap and profile-likelihood intervals.",
      "fit");
  app.add_option("FILE", options.files, "Per-trial (preferred) or summary tables")
      ->required()
      ->check(InputFile());
  app.add_option("--model", options.fit.model,
                 "Model name (lognormal, gamma, rational, blowoff) or auto (all, ranked by AICc); the "
                 "references without an optimum (constant, power) are always fitted beside it");
  std::string noise = "additive";
  app.add_option("--noise", noise,
                 "Scatter model: additive (fit C_p) or multiplicative (fit ln C_p: timing noise "
                 "that is a fraction of the time)")
      ->check(CLI::IsMember({"additive", "multiplicative"}));
  app.add_flag("--sandwich", options.fit.sandwich,
               "Standard errors from the sandwich (heteroscedasticity-robust) covariance");
  app.add_option("--loss", loss, "Loss: none, huber or cauchy")
      ->check(CLI::IsMember({"none", "huber", "cauchy"}));
  app.add_option("--loss-scale", options.fit.loss_scale,
                 "Robust loss scale in residual units (C_p, or ln C_p with --noise multiplicative; 0 = "
                 "automatic from the residual spread)");
  app.add_flag("--joint", options.fit.joint,
               "Share D* and the shape across sessions, one C_p level per session");
  app.add_option("--bootstrap", options.fit.bootstrap, "Bootstrap resamples (0 = none)");
  app.add_option("--seed", options.fit.seed, "Seed of the bootstrap's random stream");
  bool no_profile = false;
  app.add_flag("--no-profile", no_profile, "Skip the profile-likelihood intervals");
  app.add_option("--experiment", experiments,
                 "Experiments to fit (default spot_coarse and spot_fine)")
      ->check(CLI::IsMember({"spot_coarse", "spot_fine", "lateral_speed", "harvest"}));
  app.add_option("--session", options.data.sessions, "Sessions to fit (default all)");
  AddFormatOption(app, &options.format, {OutputFormat::kText, OutputFormat::kJson});
  app.add_option("-o,--output", options.output,
                 "Write to this file (atomically) instead of stdout");
  if (int rc = ParseArgs(app, std::move(args), ctx); rc >= 0) return rc;
  fit::FromString(loss, &options.fit.loss);
  optimum::FromString(noise, &options.fit.noise);
  options.fit.profile = !no_profile;
  if (!experiments.empty()) {
    options.data.experiments.clear();
    for (const auto& e : experiments) {
      Experiment x;
      FromString(e, &x);
      options.data.experiments.push_back(x);
    }
  }
  return RunFit(options, ctx);
}

}  // namespace stemcut::cli
