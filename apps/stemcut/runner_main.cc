// stemcut-commands: the command runner the stemcut executable hands its
// heavier commands to (see main.cc). It runs any command line stemcut takes.
#include <unistd.h>

#include <iostream>
#include <string>
#include <vector>

#include "stemcut/cli/cli.h"

int main(int argc, char** argv) {
  std::ios::sync_with_stdio(false);
  std::vector<std::string> args(argv + 1, argv + argc);
  stemcut::cli::Context ctx{std::cout, std::cerr, ::isatty(STDERR_FILENO) == 1};
  const int rc = stemcut::cli::Run(std::move(args), ctx);
  std::cout.flush();
  return rc;
}
