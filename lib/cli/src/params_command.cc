#include "stemcut/cli/params_command.h"

#include <ostream>

#include "common.h"
#include "stemcut/paramio/param_files.h"

namespace stemcut::cli {

int RunParams(const ParamsCommandOptions& options, Context& ctx) {
  return Guarded("params", ctx, [&] {
    paramio::ParamForm form;
    const params::ParamSet set = paramio::ReadParamFile(options.file, &form);
    if (options.action == "check") {
      ctx.out << options.file << ": ok (" << paramio::ToString(form) << ", schema version "
              << params::kSchemaVersion << ")"
              << (set.values_confirmed ? ""
                                       : "; values_confirmed is 0: tuned from placeholder inputs, "
                                         "so stemcut push refuses it without --allow-unconfirmed")
              << "\n";
      return kExitOk;
    }
    const OutputTable table = paramio::ParamsTable(set);
    std::string content;
    switch (options.format) {
      case OutputFormat::kJson:
        content = paramio::ParamsToJson(set);
        break;
      case OutputFormat::kCsv:
        content = ToCsv(table);
        break;
      default:
        content = ToMarkdown(table, 6);
        break;
    }
    ctx.out << content;
    return kExitOk;
  });
}

int ParamsMain(std::vector<std::string> args, Context& ctx) {
  ParamsCommandOptions options;
  options.format = OutputFormat::kMd;
  CLI::App app("Decode and validate a parameter file (params.bin, params.json or params.h).",
               "params");
  app.add_option("ACTION", options.action, "show or check")
      ->required()
      ->check(CLI::IsMember({"show", "check"}));
  app.add_option("FILE", options.file, "Parameter file")->required()->check(InputFile());
  AddFormatOption(app, &options.format,
                  {OutputFormat::kMd, OutputFormat::kCsv, OutputFormat::kJson});
  if (int rc = ParseArgs(app, std::move(args), ctx); rc >= 0) return rc;
  return RunParams(options, ctx);
}

}  // namespace stemcut::cli
