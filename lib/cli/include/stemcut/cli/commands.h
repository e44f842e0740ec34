// Each subcommand's work as a function of an options struct.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "stemcut/cli/cli.h"
#include "stemcut/core/output_table.h"
#include "stemcut/optimum/cp_data.h"
#include "stemcut/optimum/cp_fit.h"
#include "stemcut/synth/study.h"
#include "stemcut/tune/tune.h"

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

struct ParamsCommandOptions {
  std::string action = "show";  // show or check
  std::string file;             // params.bin, params.json or params.h
  OutputFormat format = OutputFormat::kMd;
};
int RunParams(const ParamsCommandOptions& options, Context& ctx);

struct SynthStudyCommandOptions {
  std::string curve;  // "MODEL:param=value,..." (see synth::ParseTrueCurve)
  synth::StudyOptions study;
  std::string output;  // "" = stdout
};
int RunSynthStudy(const SynthStudyCommandOptions& options, Context& ctx);

}  // namespace stemcut::cli
