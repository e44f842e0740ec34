// `stemcut params`: the one command of the light front (see cli.h), so its
// options live apart from commands.h and pull in nothing heavier than the
// parameter files.
#pragma once

#include <string>

#include "stemcut/cli/cli.h"
#include "stemcut/core/output_table.h"

namespace stemcut::cli {

struct ParamsCommandOptions {
  std::string action = "show";  // show or check
  std::string file;             // params.bin, params.json or params.h
  OutputFormat format = OutputFormat::kMd;
};
int RunParams(const ParamsCommandOptions& options, Context& ctx);

}  // namespace stemcut::cli
