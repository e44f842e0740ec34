#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>
#include <ostream>

#include "common.h"
#include "stemcut/cli/commands.h"
#include "stemcut/core/error.h"
#include "stemcut/study/run.h"

namespace stemcut::cli {

int RunManifest(const RunCommandOptions& options, Context& ctx) {
  return Guarded("run", ctx, [&] {
    const study::Manifest manifest = study::ReadManifest(options.manifest);
    study::RunOptions run = options.run;
    run.progress = [&](int stage, int stages, const std::string& what) {
      ctx.err << fmt::format("stemcut run: [{}/{}] {}\n", stage, stages, what);
      ctx.err.flush();
    };
    const study::StudyResult result = study::RunStudy(manifest, run);
    // Everything the user must know, after the stage list.
    for (const auto& w : result.warnings) ctx.err << "stemcut run: warning: " << w << "\n";
    if (result.tune) {
      for (const auto& w : result.tune->warnings) ctx.err << "stemcut run: warning: " << w << "\n";
    }
    for (const auto& f : result.flags) ctx.err << "stemcut run: flag: " << f.Text() << "\n";
    for (const auto& x : result.manifest.exclusions) {
      ctx.err << "stemcut run: excluded "
              << (x.trial.empty() ? "video " + x.video : "trial " + x.trial) << ": " << x.reason
              << "\n";
    }
    ctx.err << fmt::format("stemcut run: study '{}': {} files written under {} and {}\n",
                           manifest.study, result.written.size(),
                           (std::filesystem::path(manifest.dir) / result.manifest.fits_dir)
                               .lexically_normal()
                               .string(),
                           (std::filesystem::path(manifest.dir) / result.manifest.reports_dir)
                               .lexically_normal()
                               .string());
    return kExitOk;
  });
}

int RunMain(std::vector<std::string> args, Context& ctx) {
  RunCommandOptions options;
  bool no_cache = false;
  options.run.cache_dir = DefaultCacheDir();
  CLI::App app(
      "Run a study from its manifest: time the videos, join the times to the tables, tabulate, "
      "analyse lateral speed, fit, tune, export and write the report.",
      "run");
  CLI::Option* manifest = app.add_option("manifest", options.manifest,
                                         "Study manifest (YAML); default: the shipped paper study");
  app.add_option("--fits-dir", options.run.fits_dir,
                 "Write fits here instead of the manifest's outputs.fits");
  app.add_option("--reports-dir", options.run.reports_dir,
                 "Write the report here instead of the manifest's outputs.reports");
  app.add_option("-j,--jobs", options.run.jobs, "Videos timed at once");
  app.add_flag(
      "--strict", options.run.strict,
      "Stop at the first stage that raises a data flag (a doubtful video or an outlying trial)");
  app.add_option("--cache", options.run.cache_dir,
                 "Video timing cache (default ~/.cache/stemcut/time)");
  app.add_flag("--no-cache", no_cache, "Neither read nor write the timing cache");
  if (int rc = ParseArgs(app, std::move(args), ctx); rc >= 0) return rc;
  if (no_cache) options.run.cache_dir.clear();
  if (manifest->count() == 0) options.manifest = ShippedFile(options.manifest);
  return RunManifest(options, ctx);
}

}  // namespace stemcut::cli
