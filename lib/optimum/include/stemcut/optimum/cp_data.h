// The data a C_p(D) fit sees: one point per trial (preferred) or per published
// summary row, collected from a TrialSet.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "stemcut/core/data_checks.h"
#include "stemcut/trials/trial.h"

namespace stemcut::optimum {

enum class DataKind { kTrials, kSummaries };
const char* ToString(DataKind kind);

struct CpPoint {
  double spot_diameter_mm = 0.0;
  double pierce_constant_mm2_s = 0.0;
  std::optional<double> sigma;  // standard deviation of this value when known
  int n = 1;                    // trials behind the point (summary rows: their n)
  int session = 0;              // index into CpData::sessions
  int setting = 0;              // index of its (session, spot diameter) setting
  std::string label;            // trial_id, or file:line of a summary row
};

struct CpData {
  DataKind kind = DataKind::kTrials;
  std::vector<CpPoint> points;
  std::vector<std::string> sessions;  // in order of first appearance
  // How points are weighted: "none", "1/sigma, sigma = sd/sqrt(n)" or "relative sqrt(n)".
  std::string weighting = "none";
  bool sigma_known = false;
  std::vector<std::string> warnings;

  int num_distinct_diameters() const;
  // Fit weights of `points` (these data's points or a resample of them) under
  // this data's weighting: 1/σ, √n, or none (empty).
  std::vector<double> WeightsOf(const std::vector<CpPoint>& points) const;
};

struct CpDataOptions {
  // Which experiments hold pierce trials to fit. Spot sweeps by default.
  std::vector<Experiment> experiments = {Experiment::kSpotCoarse, Experiment::kSpotFine};
  // Sessions to keep; empty keeps all.
  std::vector<std::string> sessions;
};

// Collects C_p points. Per-trial rows give C_p = φ_s · φ_ls / t_p; summary
// rows give their published C_p, or the one recomputed from their means, with
// σ = sd / √n when every row publishes pierce_constant_mm2_s_sd. Throws
// InputError when there is nothing to fit or the set mixes trials and summaries.
CpData CollectCpData(const TrialSet& set, const CpDataOptions& options = {});

// The trial rules of core/data_checks.h on per-trial data (summary rows are
// not checked): outliers of ln C_p within their setting, and against the
// spread pooled over all settings. DataFlag::item is the trial's label.
std::vector<DataFlag> CheckCpData(const CpData& data);

}  // namespace stemcut::optimum
