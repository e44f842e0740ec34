// Fitting C_p against spot diameter and locating the optimum D* with honest
// uncertainty.
//
// Every model of the library is written with the peak C* and its position D*
// as parameters (stemcut/models), so their covariance-based errors come
// straight from the fit. Three 95% intervals are reported for each:
//   covariance  value ± q · se, q = t(0.975, dof) when σ is unknown (errors
//               scaled by χ²/dof), the normal 1.96 when σ is known;
//   bootstrap   percentile interval of refits on resampled data: cases (trials
//               resampled with replacement within each setting, keeping the
//               design), parametric (summary rows with sd: each mean redrawn
//               from N(mean, sd/√n)) or rows (summary rows without sd,
//               resampled whole within each session), each refit started from
//               the full-data optimum, failed refits counted;
//   profile     the set of values whose profiled objective S stays below
//               S_min · (1 + F(0.95; 1, dof) / dof) (σ unknown) or
//               S_min + χ²(0.95; 1) (σ known), found by bracketing and
//               bisection with the other parameters re-optimised.
// A joint fit shares D* and the shape parameters across sessions and gives
// each session its own level C*_s; a session's factor is C*_s / C*_first.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "stemcut/fit/result.h"
#include "stemcut/models/model.h"
#include "stemcut/optimum/cp_data.h"

namespace stemcut::optimum {

enum class BootstrapMethod { kNone, kCases, kParametric, kRows };

// How the scatter of C_p is modelled. Additive: residuals C_p − f(D) of one
// spread. Multiplicative: residuals ln C_p − ln f(D), for timing noise that
// is a fraction of the time (the spread of C_p then grows with its level).
enum class NoiseModel { kAdditive, kMultiplicative };
const char* ToString(NoiseModel noise);
bool FromString(std::string_view name, NoiseModel* noise);
const char* ToString(BootstrapMethod method);
bool FromString(std::string_view name, BootstrapMethod* method);

struct CpFitOptions {
  // A model name from the library, or "auto": fit every model, rank by AICc.
  std::string model = "auto";
  // Additive (fit C_p) or multiplicative (fit ln C_p) scatter.
  NoiseModel noise = NoiseModel::kAdditive;
  // The sandwich (heteroscedasticity-robust) covariance for the standard
  // errors and covariance intervals; robust losses always use it.
  bool sandwich = false;
  // Robust loss for outlying trials.
  fit::LossType loss = fit::LossType::kNone;
  // Loss scale in residual units (C_p in mm²/s, ln C_p with the multiplicative noise
  // model, or σ units when σ is known); 0 = automatic:
  // 1.345 (Huber) or 2.385 (Cauchy) times the robust spread 1.4826 · MAD of the
  // least-squares residuals.
  double loss_scale = 0.0;
  // Share D* and the shape across sessions, one level C* per session.
  bool joint = false;
  // Bootstrap resamples (0 = none) and the seed of their random stream.
  int bootstrap = 0;
  uint64_t seed = 1;
  // Profile-likelihood intervals for D* and C*.
  bool profile = true;

  bool Validate(std::string* error) const;
};

using fit::Interval;  // a 95% interval whose bounds may be missing, with the reason

struct Estimate {
  std::string name;  // parameter name, e.g. "d_star_mm" or "c_star_mm2_s[paper_fine]"
  double value = 0.0;
  std::optional<double> standard_error;
  // From the sandwich covariance, which holds when the spread varies from
  // point to point (computed beside the fit's own for the main fits).
  std::optional<double> sandwich_standard_error;
  Interval ci95;  // covariance based
  Interval ci95_bootstrap;
  Interval ci95_profile;
};

struct SessionLevel {
  std::string session;
  Estimate c_star;                  // this session's peak C_p
  double factor = 1.0;              // C*_s / C*_first
  std::optional<double> factor_se;  // delta method
};

struct Outlier {
  std::string label;
  double spot_diameter_mm = 0.0;
  double pierce_constant_mm2_s = 0.0;
  double residual = 0.0;     // weighted residual, data − model
  double loss_weight = 1.0;  // the robust loss's weight ρ'(r²) (1 = least squares)
};

struct BootstrapSummary {
  BootstrapMethod method = BootstrapMethod::kNone;
  int requested = 0;
  int failed = 0;
  uint64_t seed = 0;
};

struct ModelFit {
  std::string name;
  std::string formula;
  bool joint = false;
  fit::FitResult fit;
  Estimate d_star;                     // spot_diameter_mm of the optimum
  Estimate c_star;                     // peak C_p (of the first session in a joint fit)
  std::vector<SessionLevel> sessions;  // joint fits: one per session
  double loss_scale = 0.0;             // the scale used (robust fits)
  std::vector<Outlier> outliers;       // robust fits: points the loss weights below 0.5
  BootstrapSummary bootstrap;
  // Parameter vectors of the successful bootstrap refits, in fit order.
  std::vector<std::vector<double>> bootstrap_params;
  int rank = 0;  // 1 = lowest AICc; 0 = unusable
  // Spot diameters no more than the model's parameters: the curve passes
  // through the setting means and the shape alone places D*.
  bool saturated = false;
  std::optional<double> delta_aicc;
  std::optional<double> akaike_weight;

  // C_p of this fit at a spot diameter, for session `session`.
  double Evaluate(double spot_diameter_mm, int session = 0) const;
  // The same for any parameter vector laid out like fit.params (e.g. a bootstrap refit).
  double EvaluateWith(const std::vector<double>& params, double spot_diameter_mm,
                      int session = 0) const;

  const models::ModelInfo* info = nullptr;
  int num_levels = 1;  // leading c_star parameters: one per session (joint) or one
};

// The D* to quote, with its 95% interval: the Akaike-weighted average of
// the peaked models' D* (those with a usable, unsaturated fit and D* inside
// the tested range), on the log scale. Its standard error is Burnham and
// Anderson's unconditional one (2002, eq. 6.12),
//   s̄² = Σ w_i (s_i² + (ln D*_i − ln D̄*)²),
// with s_i each model's error of ln D* (the larger of its model-based and
// sandwich errors): it adds the spread between the models' D* (not knowing
// the shape) to each one's own error, and holds when the scatter grows with
// C_p. The interval then takes in the own log-scale interval of every model
// with 5% of the weight or more (two shapes that fit alike can place D*
// apart, and the average between them would miss both), and the best
// model's profile-likelihood interval when one was computed. With one such
// model it is that model's log-scale interval, widened to the sandwich error
// where that is larger.
struct QuotedOptimum {
  std::optional<double> d_star_mm;  // nullopt: no optimum to quote (CpFitResult::no_optimum_reason)
  Interval ci95;
  std::optional<double> log_standard_error;             // s̄
  std::vector<std::pair<std::string, double>> weights;  // model, its weight among the averaged ones
  std::string method;                                   // what the interval is, one line
  std::string why;                                      // why it is the one to quote, one line
};

struct CpFitResult {
  CpData data;
  NoiseModel noise = NoiseModel::kAdditive;  // as fitted
  // The peaked models asked for, in library order, then the reference models
  // without an optimum (constant, power law), which are always fitted.
  std::vector<ModelFit> models;
  // The model whose optimum the data support, "" when none does; then
  // no_optimum_reason says why ("no optimum within the tested range: ...",
  // "design cannot tell the shapes apart: ...", "no model gave a usable fit").
  std::string best;
  std::string no_optimum_reason;
  std::string rule;  // how `best` was chosen
  std::vector<std::string> warnings;
  // The options the fit was given and did not use as given (joint with one
  // session; the solver's own, from every model's fit), each also a warning.
  std::vector<fit::SettingChange> changed_settings;
  std::vector<DataFlag> flags;  // CheckCpData of the data (the fit keeps every point)
  QuotedOptimum quoted;         // the D* and interval to quote (empty when best is "")

  // The model called `best`, or nullptr when no optimum is supported.
  const ModelFit* Best() const;
  // The model ranked first by AICc (with or without an optimum), or nullptr
  // when no model gave a usable fit.
  const ModelFit* TopRanked() const;
  // The models in rank order, then the unusable ones in library order.
  std::vector<const ModelFit*> InRankOrder() const;
};

// Fits the data. Returns unusable models with their reasons rather than
// throwing; throws InputError only for invalid options or an unknown model.
CpFitResult FitCp(const CpData& data, const CpFitOptions& options);

}  // namespace stemcut::optimum
