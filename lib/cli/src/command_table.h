// The one table of stemcut's subcommands (internal to the cli library).
//
// Each row: where the command's code lives, its name, its main, the
// one-line summary `stemcut help` shows, and an example its --help ends with
// (run from the source tree, or with the paths of your own study). F rows are linked into the
// `stemcut` executable itself and start in a few milliseconds: they need
// only the parameter files and the core. R rows live in the command runner
// (libexec/stemcut/stemcut-commands), which links the solvers, the video stack
// and the rest; the front starts it for them (cli.h, RunWith). Help, the
// command list, man pages and completion all come from this table.
//
// To add a command: a row here, its XxxMain in a command file, and, if it is
// an F row, that file in the cli_front source list of CMakeLists.txt.
#pragma once

#include <string>
#include <vector>

#include "stemcut/cli/cli.h"

#define STEMCUT_COMMANDS(F, R)                                                                     \
  R("run", RunMain, "run a study from its manifest: videos, tables, fits, tuning, export, report", \
    "stemcut run data/studies/paper/study.yaml")                                                   \
  R("time", TimeMain, "time laser_on, pierce, detach and laser_off in trial videos",               \
    "stemcut time data/videos/trial01_pierce_30fps.mp4 --format csv")                              \
  R("time-merge", TimeMergeMain, "merge the outputs of sharded `stemcut time` runs",               \
    "stemcut time-merge shard1.json shard2.json -o timing.json")                                   \
  R("time-accuracy", TimeAccuracyMain,                                                             \
    "accuracy of `stemcut time` on synthetic videos with known truth",                             \
    "stemcut time-accuracy timing.json --format md")                                               \
  R("tabulate", TabulateMain, "derive v_p, C_p, v_c per trial and summarise per setting",          \
    "stemcut tabulate data/paper/table2_spot_coarse.csv --format md")                              \
  R("lateral", LateralMain,                                                                        \
    "does lateral laser speed change cut velocity? (regression, ANOVA, verdict)",                  \
    "stemcut lateral data/paper/table1_lateral_speed.csv --format md")                             \
  R("fit", FitMain, "fit C_p against spot diameter; rank models; optimum D* with 95% intervals",   \
    "stemcut fit data/paper/table2_spot_coarse.csv --model lognormal --format md")                 \
  R("plan", PlanMain,                                                                              \
    "where to test next: the spot diameters and trials that narrow D*'s interval most",            \
    "stemcut plan data/paper/table3_spot_fine.csv --trials 5")                                     \
  R("tune", TuneMain, "robust lens placement, cut-time model and laser on-time limit from a fit",  \
    "stemcut tune --fit fits/paper/joint.json --optics data/config/optics.yaml --harvester "       \
    "data/config/harvester.yaml --cut data/paper/harvest_demo.csv")                                \
  R("export", ExportMain, "write a tuned set as params.bin, params.json and params.h",             \
    "stemcut export fits/paper/tuned.json --out-dir params/")                                      \
  F("params", ParamsMain, "show or check a parameter file (bin, json or header)",                  \
    "stemcut params check fits/paper/params.bin")                                                  \
  R("sim", SimMain, "simulate a harvest: the controller against a plant model, with faults",       \
    "stemcut sim data/sim/scene.yaml --compare")                                                   \
  R("push", PushMain, "send a parameter set to the controller over its serial port",               \
    "stemcut push fits/paper/params.bin --port /dev/ttyACM0")                                      \
  R("status", StatusMain, "the controller's state, alarm and parameters, over its serial port",    \
    "stemcut status --port /dev/ttyACM0")                                                          \
  R("targets", TargetsMain, "send a list of harvest targets to the controller",                    \
    "stemcut targets fits/localize/targets.csv --port /dev/ttyACM0")                               \
  R("control", ControlMain, "send home, start, stop or reset to the controller",                   \
    "stemcut control stop --port /dev/ttyACM0")                                                    \
  R("harvest", HarvestMain, "load targets, home, start and follow the controller's harvest",       \
    "stemcut harvest data/sim/scene.yaml --port /dev/ttyACM0")                                     \
  R("localize", LocalizeMain,                                                                      \
    "find the fruit in two RGB-D cameras: targets for the controller and a sim scene",             \
    "stemcut localize cam1.yaml cam2.yaml --rig data/localize/rig.yaml --targets-out targets.csv") \
  R("localize-accuracy", LocalizeAccuracyMain,                                                     \
    "accuracy of `stemcut localize` on synthetic scenes with known truth",                         \
    "stemcut localize-accuracy suite/")                                                            \
  R("synth", SynthMain, "generate seeded synthetic studies and trial videos with a known truth",   \
    "stemcut synth video trial.mp4")                                                               \
  F("help", HelpMain, "list commands, or show one command's help", "stemcut help time")            \
  F("version", VersionMain, "print the version and git commit", "stemcut version")

namespace stemcut::cli {

#define STEMCUT_DECLARE_COMMAND(name, fn, summary, example) \
  int fn(std::vector<std::string> args, Context& ctx);
STEMCUT_COMMANDS(STEMCUT_DECLARE_COMMAND, STEMCUT_DECLARE_COMMAND)
#undef STEMCUT_DECLARE_COMMAND

}  // namespace stemcut::cli
