#include <fmt/format.h>

#include <ostream>

#include "common.h"
#include "stemcut/cli/commands.h"
#include "stemcut/core/atomic_file.h"
#include "stemcut/core/error.h"
#include "stemcut/core/json_input.h"
#include "stemcut/models/all_models.h"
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

namespace {

// The C_p points of the tables, the readers' warnings on stderr.
optimum::CpData ReadCpData(const std::vector<std::string>& files,
                           const optimum::CpDataOptions& options, const char* command,
                           Context& ctx) {
  ReadReport report;
  const TrialSet set = ReadTrialTables(files, &report);
  for (const auto& w : report.warnings)
    ctx.err << "stemcut " << command << ": warning: " << w << "\n";
  return optimum::CollectCpData(set, options);
}

}  // namespace

int RunFit(const FitCommandOptions& options, Context& ctx) {
  return Guarded("fit", ctx, [&] {
    std::string error;
    if (!options.Validate(&error)) throw InputError(error);
    const optimum::CpData data = ReadCpData(options.files, options.data, "fit", ctx);
    const optimum::CpFitResult result = optimum::FitCp(data, options.fit);
    for (const auto& w : result.warnings) ctx.err << "stemcut fit: warning: " << w << "\n";
    for (const auto& f : result.flags) ctx.err << "stemcut fit: flag: " << f.Text() << "\n";
    const std::string content =
        options.format == OutputFormat::kJson
            ? DumpJson(optimum::FitJson(result, options.fit, options.files)) + "\n"
            : optimum::FitText(result);
    Emit(content, options.output, ctx);
    if (!result.TopRanked()) {
      ctx.err
          << "stemcut fit: no model gave a usable fit (see the report for each model's reason)\n";
      return kExitBadInput;
    }
    if (result.best.empty()) ctx.err << "stemcut fit: " << result.no_optimum_reason << "\n";
    return kExitOk;
  });
}

// The fit's options on a command line: --model, --noise, --sandwich, --loss,
// --loss-scale, --joint, --bootstrap, --seed, --no-profile, --experiment,
// --session. Finish() after parsing applies the ones held as text.
class FitOptionBinding {
 public:
  FitOptionBinding(CLI::App& app, optimum::CpFitOptions* fit, optimum::CpDataOptions* data)
      : fit_(fit), data_(data) {
    std::string references;
    for (const models::ModelInfo& m : models::ReferenceModels()) {
      references += (references.empty() ? "" : ", ") + std::string(m.name);
    }
    app.add_option("--model", fit->model,
                   "Model name (" + models::ModelNamesList() +
                       ") or auto (all, ranked by AICc); the references without an optimum (" +
                       references + ") are always fitted beside it");
    app.add_option("--noise", noise_,
                   "Scatter model: additive (fit C_p) or multiplicative (fit ln C_p: timing noise "
                   "that is a fraction of the time)")
        ->check(CLI::IsMember({"additive", "multiplicative"}));
    app.add_flag("--sandwich", fit->sandwich,
                 "Standard errors from the sandwich (heteroscedasticity-robust) covariance");
    app.add_option("--loss", loss_, "Loss: none, huber or cauchy")
        ->check(CLI::IsMember({"none", "huber", "cauchy"}));
    app.add_option("--loss-scale", fit->loss_scale,
                   "Robust loss scale in residual units (C_p, or ln C_p with --noise "
                   "multiplicative; 0 = automatic from the residual spread)");
    app.add_flag("--joint", fit->joint,
                 "Share D* and the shape across sessions, one C_p level per session");
    app.add_option("--bootstrap", fit->bootstrap, "Bootstrap resamples (0 = none)");
    app.add_option("--seed", fit->seed, "Seed of the bootstrap's random stream");
    app.add_flag("--no-profile", no_profile_, "Skip the profile-likelihood intervals");
    app.add_option("--experiment", experiments_,
                   "Experiments to fit (default spot_coarse and spot_fine)")
        ->check(CLI::IsMember({"spot_coarse", "spot_fine", "lateral_speed", "harvest"}));
    app.add_option("--session", data->sessions, "Sessions to fit (default all)");
  }

  void Finish() {
    fit::FromString(loss_, &fit_->loss);
    optimum::FromString(noise_, &fit_->noise);
    fit_->profile = !no_profile_;
    if (experiments_.empty()) return;
    data_->experiments.clear();
    for (const auto& e : experiments_) {
      Experiment x;
      FromString(e, &x);
      data_->experiments.push_back(x);
    }
  }

 private:
  optimum::CpFitOptions* fit_;
  optimum::CpDataOptions* data_;
  std::string noise_ = "additive", loss_ = "none";
  bool no_profile_ = false;
  std::vector<std::string> experiments_;
};

int FitMain(std::vector<std::string> args, Context& ctx) {
  FitCommandOptions options;
  options.format = OutputFormat::kText;
  CLI::App app(
      "Fit the stem pierce constant C_p against spot diameter, rank the models and locate the "
      "optimum spot diameter D* with covariance, bootstrap and profile-likelihood intervals.",
      "fit");
  app.add_option("FILE", options.files, "Per-trial (preferred) or summary tables")
      ->required()
      ->check(InputFile());
  FitOptionBinding binding(app, &options.fit, &options.data);
  AddFormatOption(app, &options.format, {OutputFormat::kText, OutputFormat::kJson});
  app.add_option("-o,--output", options.output,
                 "Write to this file (atomically) instead of stdout");
  if (int rc = ParseArgs(app, std::move(args), ctx); rc >= 0) return rc;
  binding.Finish();
  return RunFit(options, ctx);
}

bool PlanCommandOptions::Validate(std::string* error) const {
  if (files.empty()) {
    *error = "no input tables given";
    return false;
  }
  if (format != OutputFormat::kText && format != OutputFormat::kJson) {
    *error = "--format must be text or json";
    return false;
  }
  return fit.Validate(error) && plan.Validate(error);
}

int RunPlan(const PlanCommandOptions& options, Context& ctx) {
  return Guarded("plan", ctx, [&] {
    std::string error;
    if (!options.Validate(&error)) throw InputError(error);
    const optimum::CpData data = ReadCpData(options.files, options.data, "plan", ctx);
    const optimum::Plan plan = optimum::PlanNextTrials(data, options.fit, options.plan);
    OutputTable table;
    table.columns = {"rank",   "design",        "spots_mm (trials)", "median_ci95_width_mm",
                     "vs_now", "refits_quoting"};
    int rank = 0;
    for (const optimum::PlannedDesign& d : plan.designs) {
      std::string spots;
      for (const auto& [spot, count] : d.spots)
        spots += fmt::format("{}{:.3g} ({})", spots.empty() ? "" : ", ", spot, count);
      table.AddRow({static_cast<long long>(++rank), d.name, spots,
                    d.median_width_mm ? Cell(*d.median_width_mm) : Cell(),
                    d.median_width_mm && plan.current_width_mm
                        ? Cell(*d.median_width_mm / *plan.current_width_mm)
                        : Cell(),
                    d.quoted_share});
    }
    std::string content;
    if (options.format == OutputFormat::kJson) {
      nlohmann::json j;
      j["schema"] = "stemcut.plan/1";
      j["inputs"] = options.files;
      j["model"] = plan.model;
      j["d_star_mm"] = plan.d_star_mm;
      j["relative_scatter"] = plan.relative_scatter;
      j["current_ci95_width_mm"] =
          plan.current_width_mm ? nlohmann::json(*plan.current_width_mm) : nlohmann::json(nullptr);
      j["trials"] = plan.trials;
      j["simulations"] = plan.simulations;
      j["session"] = plan.session;
      j["designs"] = ToJsonRows(table);
      content = DumpJson(j) + "\n";
    } else {
      content = fmt::format(
          "Next {} trials (session {}), each design simulated {} times from the {} fit (D* = "
          "{:.4g} mm, trial scatter {:.3g} in ln C_p) and refitted; quoted D* interval now {}:\n\n",
          plan.trials, plan.session, plan.simulations, plan.model, plan.d_star_mm,
          plan.relative_scatter,
          plan.current_width_mm ? fmt::format("{:.4g} mm wide", *plan.current_width_mm)
                                : std::string("not quoted"));
      content += ToMarkdown(table, 4) + "\n";
      if (!plan.designs.empty() && plan.designs.front().median_width_mm) {
        content += fmt::format(
            "Plan: {}: the quoted 95% interval of D* is expected to narrow to {:.4g} mm.\n",
            plan.designs.front().name, *plan.designs.front().median_width_mm);
      }
    }
    if (!options.template_csv.empty() && !plan.designs.empty()) {
      WriteFileAtomic(options.template_csv,
                      optimum::PlanTemplateCsv(plan.designs.front(), plan.session));
      ctx.err << "stemcut plan: wrote the trial template " << options.template_csv
              << " (fill in stem_diameter_mm "
              << "and pierce_time_s)\n";
    }
    Emit(content, options.output, ctx);
    return kExitOk;
  });
}

int PlanMain(std::vector<std::string> args, Context& ctx) {
  PlanCommandOptions options;
  CLI::App app(
      "Where to test next: the spot diameters and trial counts that narrow the quoted D* interval "
      "most, found by simulating the next trials from the current fit and refitting.",
      "plan");
  app.add_option("FILE", options.files,
                 "Per-trial (preferred) or summary tables, as for `stemcut fit`")
      ->required()
      ->check(InputFile());
  FitOptionBinding binding(app, &options.fit, &options.data);
  app.add_option("--spots", options.plan.candidate_spots_mm,
                 "Spot diameters the optics can make, mm, comma separated (default: the tested "
                 "ones and the midpoints between them)")
      ->delimiter(',');
  app.add_option("--trials", options.plan.trials, "New trials to place")->default_val(10);
  app.add_option("--simulations", options.plan.simulations, "Simulated studies per design")
      ->default_val(40);
  app.add_option("--plan-seed", options.plan.seed, "Seed of the simulated trials")->default_val(1);
  app.add_option("--for-session", options.plan.session,
                 "Session the new trials belong to (default the first)");
  app.add_option("--template", options.template_csv,
                 "Write the best design as a per-trial CSV template to fill in (atomically)");
  AddFormatOption(app, &options.format, {OutputFormat::kText, OutputFormat::kJson});
  app.add_option("-o,--output", options.output,
                 "Write to this file (atomically) instead of stdout");
  if (int rc = ParseArgs(app, std::move(args), ctx); rc >= 0) return rc;
  binding.Finish();
  return RunPlan(options, ctx);
}

}  // namespace stemcut::cli
