// tabulate and lateral: the two commands that read trial tables and report on them.
#include <ostream>

#include "common.h"
#include "stemcut/analysis/render.h"
#include "stemcut/analysis/tabulate.h"
#include "stemcut/cli/commands.h"
#include "stemcut/core/data_checks.h"
#include "stemcut/core/error.h"
#include "stemcut/core/json_input.h"
#include "stemcut/optimum/cp_data.h"
#include "stemcut/trials/table_reader.h"

namespace stemcut::cli {
namespace {

void PrintWarnings(const ReadReport& report, std::string_view command, Context& ctx) {
  for (const auto& w : report.warnings)
    ctx.err << "stemcut " << command << ": warning: " << w << "\n";
}

}  // namespace

bool TabulateOptions::Validate(std::string* error) const {
  if (files.empty()) {
    *error = "no input tables given";
    return false;
  }
  if (format == OutputFormat::kText) {
    *error = "--format must be csv, json or md";
    return false;
  }
  return true;
}

int RunTabulate(const TabulateOptions& options, Context& ctx) {
  return Guarded("tabulate", ctx, [&] {
    std::string error;
    if (!options.Validate(&error)) throw InputError(error);
    ReadReport report;
    const TrialSet set = ReadTrialTables(options.files, &report);
    PrintWarnings(report, "tabulate", ctx);
    const TabulateResult result = Tabulate(set);
    // The pierce trials' data checks, as `stemcut fit` makes them (none for
    // tables without pierce trials, or that mix trials and summaries).
    std::vector<DataFlag> data_flags;
    try {
      data_flags = optimum::CheckCpData(optimum::CollectCpData(set));
    } catch (const InputError&) {
    }
    std::string content;
    switch (options.format) {
      case OutputFormat::kJson: {
        nlohmann::json j = TabulateJson(result, options.per_trial);
        nlohmann::json flags = nlohmann::json::array();
        for (const DataFlag& f : data_flags)
          flags.push_back({{"check", f.key()}, {"item", f.item}, {"detail", f.detail}});
        j["data_flags"] = flags;
        content = DumpJson(j) + "\n";
        break;
      }
      case OutputFormat::kMd:
        content = TabulateMarkdown(result, options.per_trial);
        break;
      default:
        content = ToCsv(options.per_trial ? SummaryAndTrialsTable(result) : TabulateTable(result));
        break;
    }
    if (options.format != OutputFormat::kMd) {
      for (const auto& flag : result.flags) ctx.err << "stemcut tabulate: note: " << flag << "\n";
    }
    for (const DataFlag& f : data_flags) ctx.err << "stemcut tabulate: flag: " << f.Text() << "\n";
    Emit(content, options.output, ctx);
    return kExitOk;
  });
}

int TabulateMain(std::vector<std::string> args, Context& ctx) {
  TabulateOptions options;
  CLI::App app("Read trial or summary tables, derive v_p, C_p and v_c, and summarise per setting.",
               "tabulate");
  app.add_option("FILE", options.files, "Per-trial or summary tables (CSV, data vocabulary)")
      ->required()
      ->check(InputFile());
  AddFormatOption(app, &options.format,
                  {OutputFormat::kCsv, OutputFormat::kJson, OutputFormat::kMd});
  app.add_flag("--per-trial", options.per_trial,
               "Add every trial with its derived quantities to the summary: json under \"trials\", "
               "md as a Trials table, csv as rows after the settings' with a first column level "
               "(setting or trial; read back, a level table gives its trials)");
  app.add_option("-o,--output", options.output,
                 "Write to this file (atomically) instead of stdout");
  if (int rc = ParseArgs(app, std::move(args), ctx); rc >= 0) return rc;
  return RunTabulate(options, ctx);
}

bool LateralCommandOptions::Validate(std::string* error) const {
  if (files.empty()) {
    *error = "no input tables given";
    return false;
  }
  return LateralOptions{alpha}.Validate(error);
}

int RunLateral(const LateralCommandOptions& options, Context& ctx) {
  return Guarded("lateral", ctx, [&] {
    std::string error;
    if (!options.Validate(&error)) throw InputError(error);
    ReadReport report;
    const TrialSet set = ReadTrialTables(options.files, &report);
    PrintWarnings(report, "lateral", ctx);
    const LateralResult result = AnalyzeLateral(set, LateralOptions{options.alpha});
    std::string content;
    switch (options.format) {
      case OutputFormat::kJson:
        content = DumpJson(LateralJson(result)) + "\n";
        break;
      case OutputFormat::kMd:
        content = LateralMarkdown(result);
        break;
      default:
        content = ToCsv(LateralTable(result));
        break;
    }
    Emit(content, options.output, ctx);
    if (options.format == OutputFormat::kCsv) ctx.err << result.verdict << "\n";
    return kExitOk;
  });
}

int LateralMain(std::vector<std::string> args, Context& ctx) {
  LateralCommandOptions options;
  CLI::App app(
      "Does lateral laser speed change the cut velocity? Regression of v_c on v_l per spot "
      "diameter, one-way ANOVA across speeds where the spread is known, and a verdict.",
      "lateral");
  app.add_option("FILE", options.files, "Per-trial or summary tables with lateral_speed_mm_s")
      ->required()
      ->check(InputFile());
  AddFormatOption(app, &options.format,
                  {OutputFormat::kCsv, OutputFormat::kJson, OutputFormat::kMd});
  app.add_option("--alpha", options.alpha, "Significance level of the verdict (default 0.05)");
  app.add_option("-o,--output", options.output,
                 "Write to this file (atomically) instead of stdout");
  if (int rc = ParseArgs(app, std::move(args), ctx); rc >= 0) return rc;
  return RunLateral(options, ctx);
}

}  // namespace stemcut::cli
