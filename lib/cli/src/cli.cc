#include "stemcut/cli/cli.h"

#include <algorithm>
#include <ostream>

#include "common.h"
#include "stemcut/version.h"

namespace stemcut::cli {

// Defined in the command files.
int TabulateMain(std::vector<std::string> args, Context& ctx);
int LateralMain(std::vector<std::string> args, Context& ctx);
int SynthMain(std::vector<std::string> args, Context& ctx);
int FitMain(std::vector<std::string> args, Context& ctx);
int TuneMain(std::vector<std::string> args, Context& ctx);
int PlanMain(std::vector<std::string> args, Context& ctx);
int ExportMain(std::vector<std::string> args, Context& ctx);
int ParamsMain(std::vector<std::string> args, Context& ctx);
int TimeMain(std::vector<std::string> args, Context& ctx);
int RunMain(std::vector<std::string> args, Context& ctx);
int TimeMergeMain(std::vector<std::string> args, Context& ctx);
int TimeAccuracyMain(std::vector<std::string> args, Context& ctx);
int SimMain(std::vector<std::string> args, Context& ctx);
int PushMain(std::vector<std::string> args, Context& ctx);
int StatusMain(std::vector<std::string> args, Context& ctx);
int TargetsMain(std::vector<std::string> args, Context& ctx);
int ControlMain(std::vector<std::string> args, Context& ctx);
int HarvestMain(std::vector<std::string> args, Context& ctx);
int LocalizeMain(std::vector<std::string> args, Context& ctx);
int LocalizeAccuracyMain(std::vector<std::string> args, Context& ctx);

namespace {

int HelpMain(std::vector<std::string> args, Context& ctx);
int VersionMain(std::vector<std::string> args, Context& ctx);

constexpr Command kCommands[] = {
    {"run", "run a study from its manifest: videos, tables, fits, tuning, export, report", &RunMain},
    {"time", "time laser_on, pierce, detach and laser_off in trial videos", &TimeMain},
    {"time-merge", "merge the outputs of sharded `stemcut time` runs", &TimeMergeMain},
    {"time-accuracy", "accuracy of `stemcut time` on synthetic videos with known truth",
     &TimeAccuracyMain},
    {"tabulate", "derive v_p, C_p, v_c per trial and summarise per setting", &TabulateMain},
    {"lateral", "does lateral laser speed change cut velocity? (regression, ANOVA, verdict)",
     &LateralMain},
    {"fit", "fit C_p against spot diameter; rank models; optimum D* with 95% intervals", &FitMain},
    {"plan", "where to test next: the spot diameters and trials that narrow D*'s interval most", &PlanMain},
    {"tune", "robust lens placement, cut-time model and laser on-time limit from a fit", &TuneMain},
    {"export", "write a tuned set as params.bin, params.json and params.h", &ExportMain},
    {"params", "show or check a parameter file (bin, json or header)", &ParamsMain},
    {"sim", "simulate a harvest: the controller against a plant model, with faults", &SimMain},
    {"push", "send a parameter set to the controller over its serial port", &PushMain},
    {"status", "the controller's state, alarm and parameters, over its serial port", &StatusMain},
    {"targets", "send a list of harvest targets to the controller", &TargetsMain},
    {"control", "send home, start, stop or reset to the controller", &ControlMain},
    {"harvest", "load targets, home, start and follow the controller's harvest", &HarvestMain},
    {"localize", "find the fruit in two RGB-D cameras: targets for the controller and a sim scene", &LocalizeMain},
    {"localize-accuracy", "accuracy of `stemcut localize` on synthetic scenes with known truth",
     &LocalizeAccuracyMain},
    {"synth", "generate seeded synthetic studies and trial videos with a known truth", &SynthMain},
    {"help", "list commands, or show one command's help", &HelpMain},
    {"version", "print the version and git commit", &VersionMain},
};

std::string VersionLine() {
  return std::string("stemcut ") + kVersion + " (commit " + kGitCommit + ")";
}

void PrintUsage(std::ostream& out) {
  out << "usage: stemcut <command> [options]\n"
         "       stemcut <command> --help\n\n"
         "Laser stem-cutting trials in, harvester settings out.\n\ncommands:\n";
  size_t width = 0;
  for (const Command& c : kCommands) width = std::max(width, c.name.size() + 2);
  for (const Command& c : kCommands) {
    out << "  " << c.name << std::string(width - c.name.size(), ' ') << c.summary << "\n";
  }
  out << "\nExit codes: 0 success, 2 bad input or usage, 3 the controller refused or did not answer,\n"
         "1 internal failure.\n"
         "Results go to stdout (--format csv|json|md), messages to stderr.\n";
}

const Command* Find(std::string_view name) {
  for (const Command& c : kCommands) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

int HelpMain(std::vector<std::string> args, Context& ctx) {
  if (args.empty()) {
    PrintUsage(ctx.out);
    return kExitOk;
  }
  if (args[0] == "--help" || args[0] == "-h") {
    ctx.out << "usage: stemcut help [COMMAND]\n\nWith no command, lists the commands; with one, shows its "
               "options (the same as 'stemcut COMMAND --help').\n";
    return kExitOk;
  }
  const Command* c = Find(args[0]);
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
  return c->main({"--help"}, ctx);
}

int VersionMain(std::vector<std::string> /*args*/, Context& ctx) {
  ctx.out << VersionLine() << "\n";
  return kExitOk;
}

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

std::span<const Command> Commands() {
  return kCommands;
}

std::string SuggestCommand(std::string_view name) {
  std::string best;
  size_t best_distance = 3;  // at most two edits away, or a prefix
  for (const Command& c : kCommands) {
    if (name.size() >= 2 && c.name.substr(0, name.size()) == name) return std::string(c.name);
    const size_t d = EditDistance(name, c.name);
    if (d < best_distance) {
      best_distance = d;
      best = c.name;
    }
  }
  return best;
}

int Run(std::vector<std::string> args, Context& ctx) {
  if (args.empty()) {
    PrintUsage(ctx.err);
    return kExitBadInput;
  }
  const std::string name = args.front();
  if (name == "--version" || name == "-V") return VersionMain({}, ctx);
  if (name == "--help" || name == "-h") return HelpMain({}, ctx);
  const Command* c = Find(name);
  if (!c) {
    ctx.err << "stemcut: '" << name << "' is not a stemcut command";
    const std::string hint = SuggestCommand(name);
    if (!hint.empty()) ctx.err << "; did you mean '" << hint << "'?";
    ctx.err << " See 'stemcut help'.\n";
    return kExitBadInput;
  }
  args.erase(args.begin());
  return Guarded(c->name, ctx, [&] { return c->main(std::move(args), ctx); });
}

}  // namespace stemcut::cli
