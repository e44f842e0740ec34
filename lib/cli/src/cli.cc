#include "stemcut/cli/cli.h"

#include <algorithm>
#include <ostream>

#include "command_table.h"
#include "common.h"
#include "stemcut/version.h"

namespace stemcut::cli {

namespace {

// Front rows carry their main; runner rows a null one (RunWith hands them on).
#define STEMCUT_FRONT_ROW(name, fn, summary, example) Subcommand{name, summary, example, &fn},
#define STEMCUT_RUNNER_ROW(name, fn, summary, example) Subcommand{name, summary, example, nullptr},
constexpr Subcommand kCommands[] = {STEMCUT_COMMANDS(STEMCUT_FRONT_ROW, STEMCUT_RUNNER_ROW)};
#undef STEMCUT_FRONT_ROW
#undef STEMCUT_RUNNER_ROW

// The runner of the current RunWith call, for `stemcut help COMMAND`.
thread_local CommandRunner current_runner = nullptr;

std::string VersionLine() {
  return std::string("stemcut ") + kVersion + " (commit " + kGitCommit + ")";
}

void PrintUsage(std::ostream& out) {
  out << "usage: stemcut <command> [options]\n"
         "       stemcut <command> --help\n\n"
         "Laser stem-cutting trials in, harvester settings out.\n\ncommands:\n";
  size_t width = 0;
  for (const Subcommand& c : kCommands) width = std::max(width, c.name.size() + 2);
  for (const Subcommand& c : kCommands) {
    out << "  " << c.name << std::string(width - c.name.size(), ' ') << c.summary << "\n";
  }
  out << "\nExit codes: 0 success, 2 bad input or usage, 3 the controller refused or did not "
         "answer,\n"
         "1 internal failure.\n"
         "Results go to stdout (--format csv|json|md), messages to stderr.\n";
}

const Subcommand* Find(std::string_view name) {
  for (const Subcommand& c : kCommands) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

}  // namespace

int HelpMain(std::vector<std::string> args, Context& ctx) {
  if (args.empty()) {
    PrintUsage(ctx.out);
    return kExitOk;
  }
  if (args[0] == "--help" || args[0] == "-h") {
    ctx.out << "usage: stemcut help [COMMAND]\n\nWith no command, lists the commands; with one, "
               "shows its options (the same as 'stemcut COMMAND --help').\n";
    return kExitOk;
  }
  const Subcommand* c = Find(args[0]);
  if (!c || c->main == &HelpMain) {
    if (!c) {
      ctx.err << "stemcut help: '" << args[0] << "' is not a stemcut command";
      const std::string hint = SuggestCommand(args[0]);
      if (!hint.empty()) ctx.err << "; did you mean '" << hint << "'?";
      ctx.err << "\n";
      return kExitBadInput;
    }
    PrintUsage(ctx.out);
    return kExitOk;
  }
  if (c->main) return c->main({"--help"}, ctx);
  return current_runner(c->name, {"--help"}, ctx);
}

int VersionMain(std::vector<std::string> /*args*/, Context& ctx) {
  ctx.out << VersionLine() << "\n";
  return kExitOk;
}

namespace {

size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      cur[j] =
          std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

}  // namespace

std::span<const Subcommand> Commands() {
  return kCommands;
}

std::string SuggestCommand(std::string_view name) {
  std::string best;
  size_t best_distance = 3;  // at most two edits away, or a prefix
  for (const Subcommand& c : kCommands) {
    if (name.size() >= 2 && c.name.substr(0, name.size()) == name) return std::string(c.name);
    const size_t d = EditDistance(name, c.name);
    if (d < best_distance) {
      best_distance = d;
      best = c.name;
    }
  }
  return best;
}

int RunWith(std::vector<std::string> args, Context& ctx, CommandRunner runner) {
  current_runner = runner;
  if (args.empty()) {
    PrintUsage(ctx.err);
    return kExitBadInput;
  }
  const std::string name = args.front();
  if (name == "--version" || name == "-V") return VersionMain({}, ctx);
  if (name == "--help" || name == "-h") return HelpMain({}, ctx);
  const Subcommand* c = Find(name);
  if (!c) {
    ctx.err << "stemcut: '" << name << "' is not a stemcut command";
    const std::string hint = SuggestCommand(name);
    ctx.err << (hint.empty() ? std::string(".") : "; did you mean '" + hint + "'?")
            << " See 'stemcut help'.\n";
    return kExitBadInput;
  }
  args.erase(args.begin());
  if (!c->main) return runner(c->name, std::move(args), ctx);
  return Guarded(c->name, ctx, [&] { return c->main(std::move(args), ctx); });
}

}  // namespace stemcut::cli
