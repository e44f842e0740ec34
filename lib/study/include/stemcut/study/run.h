// `stemcut run`: a study from its manifest to fits, parameters and a report.
//
// Stages, in order: time the videos (cached per video) → join the measured
// times to the tables' rows that name a video → tabulate → lateral-speed
// analysis → each fit → tune → export → localize the fruit (when the
// manifest has a localize section) → report. Every path it writes into
// an output is relative to the manifest, so the outputs do not depend on
// where it is run from; files are opened by joining the manifest's directory
// on (the working directory is never changed, so studies can run side by
// side in one process). The outputs are written into staging directories
// and put in place together at the end (staging.h): a run stopped at any
// point leaves the previous outputs whole. The first bad input stops it with
// the usual InputError.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "stemcut/analysis/lateral.h"
#include "stemcut/analysis/tabulate.h"
#include "stemcut/localize/localize.h"
#include "stemcut/optimum/cp_fit.h"
#include "stemcut/study/manifest.h"
#include "stemcut/trials/trial.h"
#include "stemcut/tune/tune.h"
#include "stemcut/video/batch.h"

namespace stemcut::study {

struct RunOptions {
  std::string cache_dir;    // per-video timing cache; "" = none
  int jobs = 2;             // videos timed at once
  std::string fits_dir;     // overrides the manifest's outputs.fits ("" = keep)
  std::string reports_dir;  // overrides outputs.reports ("" = keep)
  bool strict = false;      // a data flag stops the run (as the manifest's checks.strict)
  // Called at the start of each stage: (stage number from 1, stage count, what).
  std::function<void(int, int, const std::string&)> progress;
};

struct FitRun {
  FitSpec spec;
  std::vector<std::string> tables;  // as read (joined tables where videos gave times)
  optimum::CpFitResult result;
  std::string output;  // <fits>/<name>.json
};

struct LocalizeRun {
  LocalizeSpec spec;
  localize::LocalizeResult result;  // with the kept points, for the report's figures
  std::string params_label;         // where the approach offsets came from
  std::vector<std::string>
      outputs;  // targets.csv, localize.json (and scene.yaml), relative to the manifest
};

struct StudyResult {
  Manifest manifest;
  std::vector<video::VideoOutcome> videos;
  std::vector<std::string> tables;                          // the study's tables as read
  std::vector<std::pair<std::string, std::string>> inputs;  // path, SHA-256 hex, sorted by path
  TrialSet trials;                                          // all of the study's tables
  TabulateResult tabulate;
  std::optional<LateralResult> lateral;
  std::vector<FitRun> fits;
  std::optional<tune::TuneResult> tune;
  std::optional<LocalizeRun> localize;
  std::vector<std::string> written;  // output files, relative to the manifest
  std::vector<std::string>
      warnings;                 // from every stage, in order (the tune's are in tune->warnings)
  std::vector<DataFlag> flags;  // the data checks: videos, then each fit's trials (each item once)
  std::map<std::string, std::string>
      video_files;  // each video as named above → the path to open it by
};

// Runs the study and writes its outputs. Throws InputError on bad input.
StudyResult RunStudy(const Manifest& manifest, const RunOptions& options);

}  // namespace stemcut::study
