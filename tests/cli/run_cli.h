// Runs the command line in-process, as the tests of lib/cli call it.
#pragma once

#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "stemcut/cli/cli.h"

namespace stemcut::testing {

// What one `stemcut ARGS...` gave: its exit code and both streams.
struct CliResult {
  int code;
  std::string out, err;
};

inline CliResult RunCli(std::vector<std::string> args) {
  std::ostringstream out, err;
  cli::Context ctx{out, err};
  const int code = cli::Run(std::move(args), ctx);
  return {code, out.str(), err.str()};
}

}  // namespace stemcut::testing
