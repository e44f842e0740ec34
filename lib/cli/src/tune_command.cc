#include <filesystem>
#include <ostream>

#include "common.h"
#include "stemcut/cli/commands.h"
#include "stemcut/core/atomic_file.h"
#include "stemcut/core/error.h"
#include "stemcut/core/json_input.h"
#include "stemcut/core/sha256.h"
#include "stemcut/paramio/param_files.h"
#include "stemcut/tune/tune.h"

namespace stemcut::cli {

int RunTune(const TuneCommandOptions& options, Context& ctx) {
  return Guarded("tune", ctx, [&] {
    const tune::TuneResult result = tune::Tune(options.tune);
    for (const auto& w : result.warnings) ctx.err << "stemcut tune: warning: " << w << "\n";
    const std::string content = options.format == OutputFormat::kJson
                                    ? DumpJson(tune::TuneJson(result)) + "\n"
                                    : tune::TuneText(result);
    Emit(content, options.output, ctx);
    return kExitOk;
  });
}

int TuneMain(std::vector<std::string> args, Context& ctx) {
  TuneCommandOptions options;
  std::string objective = tune::ToString(options.tune.placement.objective);
  CLI::App app(
      "Turn a C_p(D) fit into a tuned parameter set: robust lens placement over the optics "
      "tolerances (NLopt), a cut-time model with a prediction interval, and the laser on-time "
      "limit.",
      "tune");
  app.add_option("--fit", options.tune.fit_path, "Fit result (stemcut fit --format json)")
      ->required()
      ->check(InputFile());
  app.add_option("--optics", options.tune.optics_path, "Optics config (YAML)")
      ->required()
      ->check(InputFile());
  app.add_option("--harvester", options.tune.harvester_path, "Harvester config (YAML)")
      ->required()
      ->check(InputFile());
  app.add_option("--cut", options.tune.cut_tables, "Tables with cut trials for the cut-time model")
      ->required()
      ->check(InputFile());
  app.add_option("--model", options.tune.model, "Model of the fit to use (default: its best)");
  app.add_option("--session", options.tune.session,
                 "Joint fits: whose C_p level (default: the first)");
  app.add_option("--objective", objective,
                 "worst_case or expected_worst_case (over bootstrap curves)")
      ->check(CLI::IsMember({"worst_case", "expected_worst_case"}));
  AddFormatOption(app, &options.format, {OutputFormat::kText, OutputFormat::kJson});
  app.add_option("-o,--output", options.output,
                 "Write to this file (atomically) instead of stdout");
  if (int rc = ParseArgs(app, std::move(args), ctx); rc >= 0) return rc;
  tune::FromString(objective, &options.tune.placement.objective);
  return RunTune(options, ctx);
}

int RunExport(const ExportCommandOptions& options, Context& ctx) {
  return Guarded("export", ctx, [&] {
    const params::ParamSet set = tune::ParamsFromTuneJson(options.tuned);
    const std::filesystem::path dir(options.out_dir);
    const size_t bytes = paramio::WriteParamFiles(
        set, options.out_dir, std::filesystem::path(options.tuned).filename().string());
    ctx.err << "stemcut export: wrote " << (dir / "params.bin").string() << " (" << bytes
            << " bytes), params.json and params.h\n";
    return kExitOk;
  });
}

int ExportMain(std::vector<std::string> args, Context& ctx) {
  ExportCommandOptions options;
  CLI::App app(
      "Write a tuned parameter set in the three forms the controller reads: params.bin (blob with "
      "CRC-32), params.json and params.h (constexpr defaults).",
      "export");
  app.add_option("TUNED", options.tuned, "Output of stemcut tune --format json")
      ->required()
      ->check(InputFile());
  app.add_option("--out-dir", options.out_dir, "Directory for params.bin, params.json, params.h")
      ->required();
  if (int rc = ParseArgs(app, std::move(args), ctx); rc >= 0) return rc;
  return RunExport(options, ctx);
}

}  // namespace stemcut::cli
