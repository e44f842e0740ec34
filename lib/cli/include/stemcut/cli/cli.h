// The stemcut command line: one executable, a table of subcommands.
//
// Every subcommand has an options struct and a Run function that tests call
// without argv; the argv layer only fills the struct. Results go to `out`,
// logs and progress to `err`.
#pragma once

#include <iosfwd>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace stemcut::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;  // a bug or an environment failure
inline constexpr int kExitBadInput = 2;  // bad input file, option or usage
inline constexpr int kExitDevice = 3;    // the controller refused a command or did not answer

struct Context {
  std::ostream& out;
  std::ostream& err;
  bool err_is_terminal = false;  // progress bars only on a terminal
};

struct Subcommand {
  std::string_view name;
  std::string_view summary;
  std::string_view example;  // one command line; the last lines of its --help
  // Parses `args` (after the command name) and runs. Returns the exit code.
  // Null for a command that lives in the command runner (see RunWith).
  int (*main)(std::vector<std::string> args, Context& ctx);
};

// The command table, in the order `stemcut help` lists it.
std::span<const Subcommand> Commands();

// Runs `stemcut ARGS...` (args exclude the program name), every command in
// this process. Never throws. In the stemcut_cli library.
int Run(std::vector<std::string> args, Context& ctx);

// Runs one command of the runner part: `name` with `args` after it.
using CommandRunner = int (*)(std::string_view name, std::vector<std::string> args, Context& ctx);

// The dispatcher of the light front (the stemcut_cli_front library): version,
// help, the command list, suggestions and `params` run here; every other
// command (and its help) goes to `runner`. The `stemcut` executable passes a
// runner that starts libexec/stemcut/stemcut-commands, so its own start-up
// loads nothing the light commands do not need; Run passes one that calls
// the command in process.
int RunWith(std::vector<std::string> args, Context& ctx, CommandRunner runner);

// The closest command name to `name`, or empty when nothing is close.
std::string SuggestCommand(std::string_view name);

}  // namespace stemcut::cli
