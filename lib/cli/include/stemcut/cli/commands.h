// Each subcommand's work as a function of an options struct.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "stemcut/cli/cli.h"
#include "stemcut/cli/params_command.h"
#include "stemcut/core/output_table.h"
#include "stemcut/device/link_client.h"
#include "stemcut/localize/accuracy.h"
#include "stemcut/localize/sim_scene.h"
#include "stemcut/optimum/cp_data.h"
#include "stemcut/optimum/cp_fit.h"
#include "stemcut/optimum/plan.h"
#include "stemcut/sim/simulate.h"
#include "stemcut/study/run.h"
#include "stemcut/synth/rgbd_scene.h"
#include "stemcut/synth/study.h"
#include "stemcut/synth/trial_video.h"
#include "stemcut/tune/tune.h"
#include "stemcut/video/batch.h"

namespace stemcut::cli {

struct TabulateOptions {
  std::vector<std::string> files;            // trial or summary tables, at least one
  OutputFormat format = OutputFormat::kCsv;  // csv, json or md
  bool per_trial = false;                    // csv: one row per trial instead of per setting
  std::string output;                        // file to write instead of stdout ("" = stdout)

  bool Validate(std::string* error) const;
};
int RunTabulate(const TabulateOptions& options, Context& ctx);

struct LateralCommandOptions {
  std::vector<std::string> files;
  OutputFormat format = OutputFormat::kCsv;
  double alpha = 0.05;  // significance level of the verdict
  std::string output;

  bool Validate(std::string* error) const;
};
int RunLateral(const LateralCommandOptions& options, Context& ctx);

struct FitCommandOptions {
  std::vector<std::string> files;             // trial or summary tables, at least one
  optimum::CpDataOptions data;                // which experiments and sessions
  optimum::CpFitOptions fit;                  // model, loss, joint, bootstrap, seed
  OutputFormat format = OutputFormat::kText;  // text or json
  std::string output;                         // "" = stdout

  bool Validate(std::string* error) const;
};
int RunFit(const FitCommandOptions& options, Context& ctx);

struct PlanCommandOptions {
  std::vector<std::string> files;             // trial or summary tables, at least one
  optimum::CpDataOptions data;                // which experiments and sessions
  optimum::CpFitOptions fit;                  // as for fit
  optimum::PlanOptions plan;                  // candidates, trials, simulations
  std::string template_csv;                   // "" = no template
  OutputFormat format = OutputFormat::kText;  // text or json
  std::string output;                         // "" = stdout

  bool Validate(std::string* error) const;
};
int RunPlan(const PlanCommandOptions& options, Context& ctx);

struct TuneCommandOptions {
  tune::TuneOptions tune;                     // fit, configs, cut tables, objective
  OutputFormat format = OutputFormat::kText;  // text or json
  std::string output;                         // "" = stdout
};
int RunTune(const TuneCommandOptions& options, Context& ctx);

struct ExportCommandOptions {
  std::string tuned;    // stemcut tune --format json output
  std::string out_dir;  // where params.bin, params.json and params.h go
};
int RunExport(const ExportCommandOptions& options, Context& ctx);

struct SynthStudyCommandOptions {
  std::string curve;  // "MODEL:param=value,..." (see synth::ParseTrueCurve)
  synth::StudyOptions study;
  std::string output;  // "" = stdout
};
int RunSynthStudy(const SynthStudyCommandOptions& options, Context& ctx);

struct SynthVideoCommandOptions {
  std::string output;     // the video to write (extension picks the container), or
  std::string suite_dir;  // the standard suite's directory (one of the two)
  synth::TrialVideoOptions video;
  bool no_pierce = false;  // clears video.pierce_time_s
};
int RunSynthVideo(const SynthVideoCommandOptions& options, Context& ctx);

struct TimeCommandOptions {
  std::vector<std::string> videos;    // video files; a config's videos come after them
  std::string config;                 // YAML timing settings (+ videos); "" = none
  std::vector<std::string> rois;      // "spot=x,y,w,h" etc.; win over the config
  std::optional<double> capture_fps;  // given: overrides the config's capture_fps
  std::string corrections;            // corrections CSV (video paths as given here); "" = none
  video::BatchOptions batch;          // jobs, cache, review, shard (timing filled from the above)
  OutputFormat format = OutputFormat::kJson;  // json or csv
  std::string output;                         // "" = stdout
};
int RunTime(const TimeCommandOptions& options, Context& ctx);

struct TimeMergeCommandOptions {
  std::vector<std::string> inputs;  // shard documents (stemcut time --format json)
  OutputFormat format = OutputFormat::kJson;
  std::string output;
};
int RunTimeMerge(const TimeMergeCommandOptions& options, Context& ctx);

struct TimeAccuracyCommandOptions {
  std::string input;  // a stemcut time JSON document of synthetic videos with truth files
  OutputFormat format = OutputFormat::kMd;
  std::string output;
  bool strict = false;  // exit 1 when the accuracy targets are missed
};
// Prints the accuracy table; *report (optional) receives the numbers.
int RunTimeAccuracy(const TimeAccuracyCommandOptions& options, Context& ctx,
                    video::AccuracyReport* report = nullptr);

struct RunCommandOptions {
  std::string manifest = "data/studies/paper/study.yaml";  // the shipped default study
  study::RunOptions run;                                   // cache, jobs, output overrides
};
int RunManifest(const RunCommandOptions& options, Context& ctx);

struct SimCommandOptions {
  std::string scene = "data/sim/scene.yaml";  // the harvest scene
  std::string params;                         // "" = the scene's params
  bool overlap = false;                       // rehome while moving, descend while traversing
  std::string fault = "none";                 // plant::Fault name
  int fault_fruit = 1;                        // 1-based
  double fault_after_s = 0.5;                 // estop_mid_cut: into the cut, s
  bool compare = false;                       // baseline vs tuned, with and without overlaps
  bool report_lines = false;                  // the firmware's UART report format
  std::string emit_header;                    // write the firmware scene header here instead
  std::string targets;  // targets CSV the controller is sent ("" = the fruit's own)
  OutputFormat format = OutputFormat::kText;  // text/md, csv or json
  std::string output;                         // "" = stdout

  bool Validate(std::string* error) const;
};
int RunSim(const SimCommandOptions& options, Context& ctx);

struct DeviceOptions {
  std::string port;  // serial device
  int baud = 115200;
  device::LinkOptions link;  // reply timeout and attempts
};

struct PushCommandOptions {
  std::string file;  // params.bin, params.json or params.h
  DeviceOptions device;
  bool unchecked = false;          // send the file's bytes unvalidated
  bool allow_unconfirmed = false;  // send a set whose values_confirmed is 0
};
int RunPush(const PushCommandOptions& options, Context& ctx);

struct StatusCommandOptions {
  DeviceOptions device;
  OutputFormat format = OutputFormat::kText;  // text or json
};
int RunStatus(const StatusCommandOptions& options, Context& ctx);

struct TargetsCommandOptions {
  std::string file;  // a targets CSV (localize/targets.h) or a harvest scene's fruit (YAML)
  DeviceOptions device;
};
// Sends a target list to the controller (checked here against the set it runs on).
int RunTargets(const TargetsCommandOptions& options, Context& ctx);

struct ControlCommandOptions {
  std::string command;  // home, start, stop or reset
  DeviceOptions device;
};
int RunControl(const ControlCommandOptions& options, Context& ctx);

struct HarvestCommandOptions {
  std::string file;  // as for targets
  DeviceOptions device;
  double timeout_s = 900.0;  // the whole run, from the first command
  int poll_ms = 100;         // status poll interval

  bool Validate(std::string* error) const;
};
// Loads the targets, brings the controller to idle (reset, home), starts,
// and follows it until it is idle again (exit 0 when every target was
// harvested) or in alarm (exit 3).
int RunHarvest(const HarvestCommandOptions& options, Context& ctx);

struct LocalizeCommandOptions {
  std::vector<std::string>
      cameras;              // camera files (.ply, .pcd, RGB-D .yaml), in the rig's camera order
  std::string rig;          // the rig file (required)
  std::string config;       // localization settings YAML; "" = the defaults (paper's windows)
  std::string params;       // parameter set for the approach offsets and the travel check;
                            // "" = the template scene's tuned_params, else its params
  std::string targets_out;  // write the controller's targets CSV here ("" = none)
  std::string scene_out;    // write a harvest scene for `stemcut sim` here ("" = none)
  localize::SimSceneOptions scene;            // the scene's template and stem diameter
  int jobs = 1;                               // threads
  OutputFormat format = OutputFormat::kText;  // text/md, json or csv
  std::string output;                         // "" = stdout

  bool Validate(std::string* error) const;
};
int RunLocalize(const LocalizeCommandOptions& options, Context& ctx);

struct LocalizeAccuracyCommandOptions {
  std::vector<std::string>
      scenes;             // scene directories (truth.json, rig.yaml, cameras), or suites of them
  std::string config;     // localization settings YAML; "" = the defaults
  double gate_mm = 15.0;  // a cluster farther than this from a fruit's centre does not match it
  int jobs = 1;           // threads per localization
  OutputFormat format = OutputFormat::kMd;  // md, csv or json
  std::string output;                       // "" = stdout
  bool strict = false;  // exit 1 below recall or precision 0.95 or above 5 mm max centre error

  bool Validate(std::string* error) const;
};
// Prints the accuracy table; *summaries (optional) receives the numbers.
int RunLocalizeAccuracy(const LocalizeAccuracyCommandOptions& options, Context& ctx,
                        std::vector<localize::AccuracySummary>* summaries = nullptr);

struct SynthSceneCommandOptions {
  std::string out_dir;                // the scene's directory, or
  std::string suite_dir;              // the standard suite's directory (one of the two)
  int suite_scenes = 30;              // scenes in the suite, cycling the lighting presets
  synth::RgbdSceneOptions scene;      // lighting, seed, frame size, camera model
  int ripe = 6;                       // a random row: ripe fruit ...
  int unripe = 2;                     // ... and unripe ones
  std::string from_sim;               // instead: fruit where a sim scene's fruit are
  std::string rig;                    // the rig file; "" = synth::DefaultRig()
  std::string camera_format = "png";  // png (colour + depth PNGs), ply, ply-ascii, pcd or pcd-ascii

  bool Validate(std::string* error) const;
};
int RunSynthScene(const SynthSceneCommandOptions& options, Context& ctx);

}  // namespace stemcut::cli
