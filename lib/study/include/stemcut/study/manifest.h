// A study manifest (YAML): everything one `stemcut run` needs. Paths are
// relative to the manifest's directory. docs/manifest.md has every key
// (kManifestKeys below).
//
//   study: paper                      # name: [a-z0-9_-]+
//   title: The paper's published tables
//   tables: [trials.csv, ...]         # trial or summary tables (the study's data)
//   videos:                           # optional
//     timing: {roi: {...}, capture_fps: 0, ...}   # as in `stemcut time --config`
//     files: [extra.mp4]              # besides those named in the tables' `video` column
//     frame_rate: 1000                # capture rate of image sequences, frames/s (docs/timing.md)
//     regions:                        # regions of single videos, over timing.roi
//       videos/t18.mp4: {exit: [206, 70, 18, 18]}
//     corrections: corrections.csv    # events set by hand (video, event, time_s, who, why)
//   lateral: {tables: [table1.csv], alpha: 0.05}  # optional lateral-speed analysis
//   fits:                             # one or more C_p(D) fits
//     - name: joint                   # [a-z0-9_-]+; the output is <fits>/<name>.json
//       tables: [table2.csv, table3.csv]
//       sessions: [paper_coarse, paper_fine]   # optional: keep only these sessions
//       experiments: [spot_coarse, spot_fine]  # optional: which pierce experiments (default both sweeps)
//       model: auto                   # or lognormal, gamma, rational, blowoff
//       joint: true
//       noise: additive               # or multiplicative (fit ln C_p)
//       sandwich: false               # true: heteroscedasticity-robust standard errors
//       loss: none                    # none, huber, cauchy
//       bootstrap: 1000
//       seed: 1
//   tune:                             # optional
//     fit: joint                      # which fit to tune from
//     optics: optics.yaml
//     harvester: harvester.yaml
//     cut_tables: [table1.csv]
//     objective: worst_case           # or expected_worst_case
//   localize:                         # optional: find the fruit in camera data
//     cameras: [cam1.yaml, cam2.yaml]  # as `stemcut localize` takes them, in the rig's order
//     rig: rig.yaml
//     config: localize.yaml           # optional: the localization settings
//     params: params.json             # optional: approach offsets and travel; default the tuned set
//                                     # when the study tunes, else the schema's defaults
//     scene_template: scene.yaml      # optional: also write a sim scene of the targets
//   checks:                           # optional: the data checks (core/data_checks.h)
//     strict: false                   # true: a data flag stops the run (as --strict)
//     exclude:                        # items left out of every stage, each with its reason
//       - {trial: t17, reason: "stem slipped in the holder (lab book p. 12)"}
//       - {video: videos/t18.mp4, reason: "camera knocked during the trial"}
//   outputs: {fits: ../../fits/paper, reports: ../../reports/paper}
//
// A table row with a `video` and no time of its own gets the time measured in
// that video (pierce_time_s for spot sweeps, cut_time_s for cut trials).
// The localization writes <fits>/localize/{targets.csv, localize.json, scene.yaml}.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "stemcut/optimum/cp_data.h"
#include "stemcut/optimum/cp_fit.h"
#include "stemcut/tune/placement.h"
#include "stemcut/video/timing.h"

namespace stemcut::study {

// Every key a manifest takes, by section ("" is the top level; "fits[]" an
// entry of the fits list), with its meaning: the reader accepts these and no
// others, and docs/manifest.md is tested against this table.
struct ManifestKey {
  std::string_view section;
  std::string_view key;
  std::string_view meaning;
};
inline constexpr ManifestKey kManifestKeys[] = {
    {"", "study", "the study's name, [a-z0-9_-]+ (required)"},
    {"", "title", "the report's title (default: the name)"},
    {"", "tables", "trial or summary tables, the study's data (required)"},
    {"", "videos", "trial videos and how to time them (optional)"},
    {"", "lateral", "the lateral-speed analysis of cut trials (optional)"},
    {"", "fits", "one or more C_p(D) fits (required)"},
    {"", "tune", "tuning the tool from a fit (optional)"},
    {"", "localize", "finding the fruit in camera data (optional)"},
    {"", "checks", "the data checks: strict mode and exclusions (optional)"},
    {"", "outputs", "where fits and reports go (required)"},
    {"videos", "timing", "timing settings, as in `stemcut time --config` (docs/timing.md)"},
    {"videos", "files", "videos besides those the tables' video column names"},
    {"videos", "frame_rate", "capture rate of image sequences, frames/s"},
    {"videos", "regions",
     "regions of single videos, over timing.roi: {video: {exit: [x, y, w, h]}}"},
    {"videos", "corrections", "a CSV of events set by hand: video, event, time_s, who, why"},
    {"lateral", "tables", "the cut-trial tables across lateral laser speed (required)"},
    {"lateral", "alpha", "significance level of the tests (default 0.05)"},
    {"fits[]", "name", "the fit's name, [a-z0-9_-]+; its output is <fits>/<name>.json (required)"},
    {"fits[]", "tables", "the tables it fits (required)"},
    {"fits[]", "sessions", "keep only these sessions (default all)"},
    {"fits[]", "experiments", "which pierce experiments (default both spot sweeps)"},
    {"fits[]", "model", "auto, or one of lognormal, gamma, rational, blowoff (default auto)"},
    {"fits[]", "joint", "one curve shape with a C* per session (default false)"},
    {"fits[]", "noise", "additive, or multiplicative to fit ln C_p (default additive)"},
    {"fits[]", "sandwich", "heteroscedasticity-robust standard errors (default false)"},
    {"fits[]", "loss", "none, huber or cauchy (default none)"},
    {"fits[]", "bootstrap", "bootstrap resamples (default 1000)"},
    {"fits[]", "seed", "the bootstrap's seed (default 1)"},
    {"fits[]", "profile", "profile-likelihood intervals (default true)"},
    {"tune", "fit", "the fit to tune from (required)"},
    {"tune", "optics", "the optics config (required)"},
    {"tune", "harvester", "the harvester config (required)"},
    {"tune", "cut_tables", "cut-trial tables for the cut-time model (required)"},
    {"tune", "objective", "worst_case or expected_worst_case (default worst_case)"},
    {"localize", "cameras", "the camera files, in the rig's order (required)"},
    {"localize", "rig", "the rig file of base_from_camera transforms (required)"},
    {"localize", "config", "the localization settings (optional)"},
    {"localize", "params",
     "approach offsets and travel (default: the tuned set, else the schema's defaults)"},
    {"localize", "scene_template",
     "also write a sim scene of the targets from this scene (optional)"},
    {"checks", "strict", "a data flag stops the run, as --strict (default false)"},
    {"checks", "exclude", "items left out of every stage, each with its reason"},
    {"checks.exclude[]", "trial", "a trial id (this or video)"},
    {"checks.exclude[]", "video", "a video path (this or trial)"},
    {"checks.exclude[]", "reason", "why it is left out (required)"},
    {"outputs", "fits", "the fits directory (required)"},
    {"outputs", "reports", "the reports directory (required)"},
};

struct FitSpec {
  std::string name;
  std::vector<std::string> tables;  // relative to the manifest
  optimum::CpDataOptions data;      // sessions and experiments to fit
  optimum::CpFitOptions options;
};

struct TuneSpec {
  std::string fit;  // a FitSpec name
  std::string optics;
  std::string harvester;
  std::vector<std::string> cut_tables;
  tune::PlacementObjective objective = tune::PlacementObjective::kWorstCase;
};

struct LocalizeSpec {
  std::vector<std::string> cameras;  // camera files, relative to the manifest
  std::string rig;
  std::string config;          // "" = the defaults
  std::string params;          // "" = the tuned set, or the schema's defaults without a tune
  std::string scene_template;  // "" = no sim scene
};

// A trial or a video left out of the study on purpose, with the reason.
struct Exclusion {
  std::string trial;     // a trial_id, or
  std::string video;     // a video path relative to the manifest
  std::string reason;    // required, shown in the report
  SourceLocation where;  // in the manifest, for messages
};

struct Manifest {
  std::string path;   // the manifest file as given
  std::string dir;    // its directory ("" = current); every other path is relative to it
  std::string study;  // name
  std::string title;
  std::vector<std::string> tables;
  video::TimingOptions timing;
  double sequence_fps = 0.0;  // videos.frame_rate; 0 = none
  // videos.regions: by video as the study names it (relative to the manifest).
  std::map<std::string, std::array<std::optional<video::Roi>, 3>> video_regions;
  std::string corrections;               // videos.corrections; "" = none
  std::vector<std::string> video_files;  // besides the tables' video column
  std::vector<std::string> lateral_tables;
  double lateral_alpha = 0.05;
  std::vector<FitSpec> fits;
  std::optional<TuneSpec> tune;
  std::optional<LocalizeSpec> localize;
  bool strict = false;                // checks.strict
  std::vector<Exclusion> exclusions;  // checks.exclude
  std::string fits_dir;
  std::string reports_dir;
};

// Reads and checks a manifest. Throws InputError naming the file, line and
// key for unknown keys, bad values, missing files and fits the tune refers to.
Manifest ReadManifest(const std::string& path);

}  // namespace stemcut::study
