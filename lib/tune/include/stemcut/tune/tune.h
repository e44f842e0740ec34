// From a fit to a machine setting: placement, cut-time model, on-time limit
// and the parameter set the controller runs on.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "stemcut/params/schema.h"
#include "stemcut/trials/trial.h"
#include "stemcut/tune/config.h"
#include "stemcut/tune/cut_time.h"
#include "stemcut/tune/placement.h"

namespace stemcut::tune {

struct TuneOptions {
  std::string fit_path;                 // a stemcut.fit/1 JSON (fits/...)
  std::string optics_path;              // optics YAML
  std::string harvester_path;           // harvester YAML
  std::vector<std::string> cut_tables;  // tables with cut trials for the cut-time model
  std::string model;                    // "" = the fit's best model
  std::string session;                  // joint fits: whose C_p level ("" = the first)
  PlacementOptions placement;
  // The inputs as read already (e.g. cut tables with times measured in their
  // videos): used instead of reading cut_tables, which still name them.
  std::optional<TrialSet> cut_trials;
  // How each input path is named in the outputs and the provenance (a study
  // names its inputs relative to its manifest); a path not listed is named
  // as given.
  std::map<std::string, std::string> recorded_names;

  bool Validate(std::string* error) const;
};

// A C_p(D) curve read back from a fit file.
struct FittedCurve {
  std::string model;
  std::string session;
  double d_star_mm = 0.0;
  std::vector<double> params;                  // in the model's order
  std::vector<std::vector<double>> bootstrap;  // the same, per bootstrap refit
  double Evaluate(double spot_diameter_mm) const;
  double EvaluateWith(const std::vector<double>& p, double spot_diameter_mm) const;
};
FittedCurve ReadFittedCurve(const std::string& path, const std::string& model,
                            const std::string& session);

struct TuneResult {
  FittedCurve curve;
  OpticsConfig optics;
  HarvesterConfig harvester;
  PlacementResult placement;
  CutTimeModel cut;
  double on_time_upper95_s = 0.0;    // upper prediction bound, thickest stem, worst-case C_p
  double on_time_unclamped_s = 0.0;  // × safety margin
  bool on_time_clamped = false;      // the hard limit (or its floor) was applied
  params::ParamSet params;
  std::vector<std::pair<std::string, std::string>> input_sha256;  // path, hex digest
  std::vector<std::string> warnings;
};

// Throws InputError for bad inputs; the result's params always validate.
TuneResult Tune(const TuneOptions& options);

// {"schema": "stemcut.tune/1", "inputs", "curve", "placement": {"nominal", "robust", ...},
//  "cut_time_model", "on_time_limit", "params": {field: value}, "provenance", "warnings"}
nlohmann::ordered_json TuneJson(const TuneResult& result);
std::string TuneText(const TuneResult& result);
// Reads the params object back from a tune JSON file.
params::ParamSet ParamsFromTuneJson(const std::string& path);

}  // namespace stemcut::tune
