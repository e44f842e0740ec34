// The stemcut executable: the light front of the command table.
//
// Version, help, the command list and `stemcut params` run here, linked
// against nothing heavier than the parameter files, so they start in a few
// milliseconds. Every other command is handed, with its arguments untouched,
// to the command runner (stemcut-commands, which links the solvers, the
// video stack and the rest) by exec: the same process, the same stdin,
// stdout, stderr and exit code, as git does with its helpers.
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <system_error>
#include <vector>

#include "stemcut/cli/cli.h"

namespace {

namespace fs = std::filesystem;

// Where the runner lies from the directory of this executable: installed
// (STEMCUT_RUNNER_FROM_BINDIR, from the install directories), then in the
// build tree (libexec/stemcut beside the executable).
fs::path FindRunner(std::string* tried) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  const fs::path dir = ec ? fs::path(".") : self.parent_path();
  for (const fs::path& candidate : {dir / STEMCUT_RUNNER_FROM_BINDIR / "stemcut-commands",
                                    dir / "libexec" / "stemcut" / "stemcut-commands"}) {
    const fs::path p = candidate.lexically_normal();
    if (::access(p.c_str(), X_OK) == 0) return p;
    *tried += (tried->empty() ? "" : ", ") + p.string();
  }
  return {};
}

int ExecRunner(std::string_view name, std::vector<std::string> args, stemcut::cli::Context& ctx) {
  std::string tried;
  const fs::path runner = FindRunner(&tried);
  if (runner.empty()) {
    ctx.err << "stemcut: cannot find the command runner for '" << name << "' (looked for " << tried
            << "); reinstall stemcut\n";
    return stemcut::cli::kExitInternal;
  }
  std::vector<std::string> words{runner.string(), std::string(name)};
  words.insert(words.end(), std::make_move_iterator(args.begin()),
               std::make_move_iterator(args.end()));
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  ctx.out.flush();
  ctx.err.flush();
  ::execv(argv[0], argv.data());
  ctx.err << "stemcut: cannot start " << runner.string() << ": " << std::strerror(errno) << "\n";
  return stemcut::cli::kExitInternal;
}

}  // namespace

int main(int argc, char** argv) {
  std::ios::sync_with_stdio(false);
  std::vector<std::string> args(argv + 1, argv + argc);
  stemcut::cli::Context ctx{std::cout, std::cerr, ::isatty(STDERR_FILENO) == 1};
  const int rc = stemcut::cli::RunWith(std::move(args), ctx, &ExecRunner);
  std::cout.flush();
  return rc;
}
