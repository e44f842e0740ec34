// Run: every command in this process (tests, the command runner).
#include "command_table.h"
#include "common.h"

namespace stemcut::cli {
namespace {

struct RunnerRow {
  std::string_view name;
  int (*main)(std::vector<std::string> args, Context& ctx);
};

#define STEMCUT_SKIP_ROW(name, fn, summary, example)
#define STEMCUT_RUNNER_ROW(name, fn, summary, example) RunnerRow{name, &fn},
constexpr RunnerRow kRunnerRows[] = {STEMCUT_COMMANDS(STEMCUT_SKIP_ROW, STEMCUT_RUNNER_ROW)};
#undef STEMCUT_SKIP_ROW
#undef STEMCUT_RUNNER_ROW

int RunInProcess(std::string_view name, std::vector<std::string> args, Context& ctx) {
  for (const RunnerRow& row : kRunnerRows) {
    if (row.name == name) {
      return Guarded(row.name, ctx, [&] { return row.main(std::move(args), ctx); });
    }
  }
  ctx.err << "stemcut: '" << name << "' is not a stemcut command\n";
  return kExitBadInput;
}

}  // namespace

int Run(std::vector<std::string> args, Context& ctx) {
  return RunWith(std::move(args), ctx, &RunInProcess);
}

}  // namespace stemcut::cli
