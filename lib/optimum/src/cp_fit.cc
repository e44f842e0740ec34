#include "stemcut/optimum/cp_fit.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <set>

#include "stemcut/core/enum_names.h"
#include "stemcut/core/error.h"
#include "stemcut/core/number.h"
#include "stemcut/core/random.h"
#include "stemcut/fit/solver.h"
#include "stemcut/models/all_models.h"
#include "stemcut/stats/distributions.h"
#include "stemcut/stats/order.h"

namespace stemcut::optimum {

using stats::Mad;
using stats::Quantile;
namespace {

constexpr double kNormal975 = 1.959963984540054;  // z(0.975)
// The quoted D* interval takes in the own interval of every peaked model
// with at least this share of the Akaike weight (QuotedOptimum).
constexpr double kQuotedMinWeight = 0.05;
// The D* range the quote's reason names: models with this share or more.
constexpr double kQuotedRangeMinWeight = 0.01;
constexpr int kMinBootstrapFits = 20;
// Models within 2 AICc of each other have comparable support (Burnham and
// Anderson): a peak must beat every curve without one by more than this.
constexpr double kClearSupportAicc = 2.0;

// Parameter layout of every C_p fit: the level(s) C*_s first, then the model's
// remaining parameters (D*, then shape). With one level this is exactly the
// model's own order (c_star, d_star, ...).
template <typename Model>
struct CpCurve {
  std::shared_ptr<const std::vector<double>> x;
  std::shared_ptr<const std::vector<int>> level;
  int num_levels = 1;
  bool log_scale = false;  // the multiplicative noise model: ln f(D)

  template <typename T>
  T operator()(const T* p, int i) const {
    constexpr int k = static_cast<int>(Model::kParams.size());
    std::array<T, k> m;
    m[0] = p[(*level)[i]];
    for (int j = 1; j < k; ++j) m[j] = p[num_levels + j - 1];
    const T value = Model::Evaluate(m.data(), (*x)[i]);
    if (!log_scale) return value;
    using std::log;
    // A curve at zero (blowoff beyond its threshold) is far from any
    // measured C_p: a large finite residual rather than -inf.
    constexpr double kFloor = 1e-12;
    return value < T(kFloor) ? T(std::log(kFloor)) : log(value);
  }
};

template <typename Model>
const models::ModelInfo* InfoOf() {
  static const models::ModelInfo* info = models::HasOptimum<Model>()
                                             ? models::FindModel(Model::kName)
                                             : models::FindReferenceModel(Model::kName);
  return info;
}

// The level parameters of a fit: the model's first parameter, once per
// session in a joint fit ("c_star_mm2_s[paper_fine]"), once otherwise.
std::vector<std::string> LevelNames(const models::ModelInfo& info, bool joint,
                                    const std::vector<std::string>& sessions) {
  const std::string base(info.params[0].name);
  if (!joint) return {base};
  std::vector<std::string> names;
  for (const auto& s : sessions) names.push_back(models::SessionParameterName(base, s));
  return names;
}

std::vector<fit::ParameterSpec> Specs(const models::ModelInfo& info,
                                      const std::vector<std::string>& level_names) {
  std::vector<fit::ParameterSpec> specs;
  for (const auto& name : level_names) specs.push_back({name, info.params[0].positive});
  for (size_t j = 1; j < info.params.size(); ++j)
    specs.push_back({std::string(info.params[j].name), info.params[j].positive});
  return specs;
}

template <typename Model>
fit::Problem BuildProblem(const std::vector<CpPoint>& points, const std::vector<double>& weights,
                          bool sigma_known, int num_levels, bool joint,
                          const std::vector<std::string>& level_names, NoiseModel noise) {
  auto x = std::make_shared<std::vector<double>>();
  auto level = std::make_shared<std::vector<int>>();
  const bool log_scale = noise == NoiseModel::kMultiplicative;
  fit::Observations obs;
  for (size_t i = 0; i < points.size(); ++i) {
    const CpPoint& p = points[i];
    x->push_back(p.spot_diameter_mm);
    level->push_back(joint ? p.session : 0);
    obs.y.push_back(log_scale ? std::log(p.pierce_constant_mm2_s) : p.pierce_constant_mm2_s);
    // A known σ of C_p is σ / C_p in ln C_p (the delta method).
    if (!weights.empty()) {
      obs.weights.push_back(log_scale && p.sigma ? weights[i] * p.pierce_constant_mm2_s
                                                 : weights[i]);
    }
  }
  obs.sigma_known = sigma_known;
  const models::ModelInfo* info = InfoOf<Model>();
  return fit::MakeCurveProblem(CpCurve<Model>{x, level, num_levels, log_scale},
                               Specs(*info, level_names), std::move(obs));
}

// Deterministic starts from the data: each level at the highest setting mean
// of its session; D* at the best setting and on a geometric grid across the
// tested range; each shape parameter at 0.5, 1, 2 and 4.
std::vector<std::vector<double>> Starts(const std::vector<CpPoint>& points, int num_levels,
                                        bool joint, int model_params) {
  std::map<std::pair<int, double>, std::pair<double, int>> setting_sum;
  for (const auto& p : points) {
    auto& s = setting_sum[{joint ? p.session : 0, p.spot_diameter_mm}];
    s.first += p.pierce_constant_mm2_s;
    s.second += 1;
  }
  std::vector<double> level_start(num_levels, 0.0);
  double best_mean = -1.0, best_d = points.front().spot_diameter_mm;
  double xmin = kInfinity, xmax = 0.0;
  for (const auto& [key, sum] : setting_sum) {
    const double mean = sum.first / sum.second;
    level_start[key.first] = std::max(level_start[key.first], mean);
    if (mean > best_mean) best_mean = mean, best_d = key.second;
    xmin = std::min(xmin, key.second);
    xmax = std::max(xmax, key.second);
  }
  for (double& v : level_start) v = std::max(v, 1e-6);
  std::vector<double> d_candidates = {best_d};
  for (int g = 0; g < 5; ++g) {
    const double d = xmin * std::pow(xmax / xmin, (g + 0.5) / 5.0);
    if (std::abs(d / best_d - 1.0) > 0.05) d_candidates.push_back(d);
  }
  const int shapes = model_params - 2;
  const std::vector<double> shape_values =
      shapes > 0 ? std::vector<double>{0.5, 1.0, 2.0, 4.0} : std::vector<double>{0.0};
  std::vector<std::vector<double>> starts;
  for (double d : d_candidates) {
    for (double s : shape_values) {
      std::vector<double> start = level_start;
      start.push_back(d);
      for (int k = 0; k < shapes; ++k) start.push_back(s);
      starts.push_back(std::move(start));
    }
  }
  return starts;
}

// Starts of a reference model: each level through its session's geometric
// centre, the power law's exponent at -1, 0 and 1.
std::vector<std::vector<double>> ReferenceStarts(const std::vector<CpPoint>& points, int num_levels,
                                                 bool joint, int model_params) {
  std::vector<double> log_sum(num_levels, 0.0), log_d_sum(num_levels, 0.0);
  std::vector<int> count(num_levels, 0);
  for (const auto& p : points) {
    const int l = joint ? p.session : 0;
    log_sum[l] += std::log(std::max(p.pierce_constant_mm2_s, 1e-9));
    log_d_sum[l] += std::log(p.spot_diameter_mm);
    ++count[l];
  }
  const std::vector<double> exponents =
      model_params > 1 ? std::vector<double>{-1.0, 0.0, 1.0} : std::vector<double>{0.0};
  std::vector<std::vector<double>> starts;
  for (double b : exponents) {
    std::vector<double> start;
    for (int l = 0; l < num_levels; ++l) {
      const double n = std::max(count[l], 1);
      start.push_back(std::exp(log_sum[l] / n - b * log_d_sum[l] / n));
    }
    if (model_params > 1) start.push_back(b);
    starts.push_back(std::move(start));
  }
  return starts;
}

std::vector<double> Values(const fit::FitResult& r) {
  std::vector<double> v;
  for (const auto& p : r.params) v.push_back(p.value);
  return v;
}

Estimate MakeEstimate(const fit::FitResult& r, int j, bool sigma_known) {
  Estimate e;
  e.name = r.params[j].name;
  e.value = r.params[j].value;
  e.standard_error = r.params[j].standard_error;
  const size_t np = r.params.size();
  if (r.sandwich_covariance.size() == np * np && r.sandwich_covariance[j * np + j] >= 0.0) {
    e.sandwich_standard_error = std::sqrt(r.sandwich_covariance[j * np + j]);
  }
  if (e.standard_error) {
    // The parameter is positive and fitted in log space: the interval is
    // symmetric in ln θ (se of ln θ = se / θ by the delta method), so it
    // never reaches zero or below.
    const double q = sigma_known ? kNormal975 : stats::StudentTQuantile(0.975, r.dof);
    const double half_width_log = q * *e.standard_error / e.value;
    e.ci95.lo = e.value * std::exp(-half_width_log);
    e.ci95.hi = e.value * std::exp(half_width_log);
  } else {
    e.ci95.note = "no covariance";
  }
  return e;
}

struct Context {
  const CpData& data;
  const CpFitOptions& options;
  bool joint;
  int num_levels;
};

// One model fitted to the data, in the order its parts run: the problem and
// whether the data can support it (FitModel), the least-squares fit from
// every start and the robust refit (SolveWithLoss), D* and C* with their
// covariance and profile intervals and each session's level (Estimate…),
// the points a robust loss down-weights (FindOutliers), and the bootstrap
// (Bootstrap). Reference models stop after the fit.

// The least-squares fit from every start, then, with a robust loss, the refit
// from it at the loss's scale (given, or from the residuals' MAD). Returns
// the options the final fit used, for the profile and bootstrap refits.
template <typename Model>
fit::SolverOptions SolveWithLoss(const Context& ctx, const fit::Problem& problem, ModelFit* m) {
  constexpr int k = static_cast<int>(Model::kParams.size());
  constexpr bool kPeaked = models::HasOptimum<Model>();
  const CpData& data = ctx.data;
  fit::SolverOptions ls;
  ls.sandwich_covariance = ctx.options.sandwich;
  ls.also_sandwich = true;  // for the quoted interval (QuotedOptimum)
  m->fit = fit::MultiStartFit(problem,
                              kPeaked ? Starts(data.points, ctx.num_levels, ctx.joint, k)
                                      : ReferenceStarts(data.points, ctx.num_levels, ctx.joint, k),
                              ls);
  fit::SolverOptions used = ls;
  if (ctx.options.loss != fit::LossType::kNone && m->fit.usable) {
    double scale = ctx.options.loss_scale;
    if (scale <= 0.0) {
      const double sigma = 1.4826 * Mad(m->fit.residuals);
      const double tuning = ctx.options.loss == fit::LossType::kHuber ? 1.345 : 2.385;
      scale = std::max(tuning * sigma, 1e-9);
    }
    used.loss = ctx.options.loss;
    used.loss_scale = scale;
    m->loss_scale = scale;
    const int starts = m->fit.num_starts;
    m->fit = fit::Fit(problem, Values(m->fit), used);
    m->fit.num_starts = starts;
  }
  return used;
}

// D* and C* (and, in a joint fit, each session's level and its factor on
// the first session's) with covariance and profile intervals.
void EstimateOptimum(const Context& ctx, const fit::Problem& problem,
                     const fit::SolverOptions& used, ModelFit* m) {
  const CpData& data = ctx.data;
  const int d_index = ctx.num_levels;
  m->d_star = MakeEstimate(m->fit, d_index, data.sigma_known);
  m->c_star = MakeEstimate(m->fit, 0, data.sigma_known);
  if (ctx.options.profile) {
    m->d_star.ci95_profile = fit::ProfileInterval(problem, m->fit, d_index, used, data.sigma_known);
    m->c_star.ci95_profile = fit::ProfileInterval(problem, m->fit, 0, used, data.sigma_known);
  }
  if (!ctx.joint) return;
  const double c0 = m->fit.params[0].value;
  for (int s = 0; s < ctx.num_levels; ++s) {
    SessionLevel level;
    level.session = data.sessions[s];
    level.c_star = s == 0 ? m->c_star : MakeEstimate(m->fit, s, data.sigma_known);
    if (s > 0 && ctx.options.profile) {
      level.c_star.ci95_profile = fit::ProfileInterval(problem, m->fit, s, used, data.sigma_known);
    }
    const double cs = m->fit.params[s].value;
    level.factor = cs / c0;
    if (!m->fit.covariance.empty()) {
      const double var =
          level.factor * level.factor *
          (m->fit.Covariance(s, s) / (cs * cs) + m->fit.Covariance(0, 0) / (c0 * c0) -
           2.0 * m->fit.Covariance(s, 0) / (cs * c0));
      level.factor_se = std::sqrt(std::max(var, 0.0));
    }
    m->sessions.push_back(std::move(level));
  }
}

// The points the robust loss down-weights by more than half.
void FindOutliers(const CpData& data, const fit::SolverOptions& used, ModelFit* m) {
  if (used.loss == fit::LossType::kNone) return;
  for (size_t i = 0; i < data.points.size(); ++i) {
    const double r = m->fit.residuals[i];
    const double weight = fit::LossWeight(used.loss, used.loss_scale, r);
    if (weight < 0.5) {
      m->outliers.push_back({data.points[i].label, data.points[i].spot_diameter_mm,
                             data.points[i].pierce_constant_mm2_s, r, weight});
    }
  }
}

// The bootstrap: resampled data (cases, rows within a session, or means
// redrawn from their sd), each refitted from the fit's values, and the
// percentile intervals of D*, C* and each session's level.
template <typename Model>
void Bootstrap(const Context& ctx, const std::vector<std::string>& level_names,
               const fit::SolverOptions& used, ModelFit* m_out) {
  constexpr int k = static_cast<int>(Model::kParams.size());
  const CpData& data = ctx.data;
  ModelFit& m = *m_out;
  const int p = static_cast<int>(m.fit.params.size());
  const int d_index = ctx.num_levels;
  BootstrapSummary& b = m.bootstrap;
  b.requested = ctx.options.bootstrap;
  b.seed = ctx.options.seed;
  b.method = data.kind == DataKind::kTrials
                 ? BootstrapMethod::kCases
                 : (data.sigma_known ? BootstrapMethod::kParametric : BootstrapMethod::kRows);
  Random random(ctx.options.seed);
  std::map<int, std::vector<int>> by_setting, by_session;
  for (size_t i = 0; i < data.points.size(); ++i) {
    by_setting[data.points[i].setting].push_back(static_cast<int>(i));
    by_session[data.points[i].session].push_back(static_cast<int>(i));
  }
  // Refits need the optimum to far better than the interval's resolution,
  // not to machine precision: relative tolerances of 1e-10, Cholesky steps
  // on these well-posed problems, and Ceres' TinySolver where no robust loss
  // is involved (it skips ceres::Solve's per-problem set-up).
  fit::SolverOptions refit = used;
  refit.compute_covariance = false;
  refit.function_tolerance = 1e-10;
  refit.parameter_tolerance = 1e-10;
  refit.gradient_tolerance = 1e-12;
  refit.normal_equations = true;
  refit.small_solver = true;  // used when the fit has no robust loss
  const std::vector<double> start = Values(m.fit);
  std::vector<CpPoint> sample;
  for (int rep = 0; rep < b.requested; ++rep) {
    sample.clear();
    switch (b.method) {
      case BootstrapMethod::kCases:
        for (const auto& [setting, members] : by_setting) {
          for (size_t t = 0; t < members.size(); ++t) {
            sample.push_back(data.points[members[random.Below(members.size())]]);
          }
        }
        break;
      case BootstrapMethod::kRows:
        for (const auto& [session, members] : by_session) {
          for (size_t t = 0; t < members.size(); ++t) {
            sample.push_back(data.points[members[random.Below(members.size())]]);
          }
        }
        break;
      case BootstrapMethod::kParametric:
        for (const CpPoint& pt : data.points) {
          CpPoint q = pt;
          q.pierce_constant_mm2_s =
              std::max(1e-9, pt.pierce_constant_mm2_s + *pt.sigma * random.Normal());
          sample.push_back(q);
        }
        break;
      case BootstrapMethod::kNone:
        break;
    }
    std::set<double> diameters;
    std::set<int> sessions;
    for (const auto& pt : sample)
      diameters.insert(pt.spot_diameter_mm), sessions.insert(pt.session);
    if (static_cast<int>(diameters.size()) < k || static_cast<int>(sample.size()) <= p ||
        (ctx.joint && static_cast<int>(sessions.size()) < ctx.num_levels)) {
      ++b.failed;
      continue;
    }
    const fit::Problem resampled =
        BuildProblem<Model>(sample, data.WeightsOf(sample), data.sigma_known, ctx.num_levels,
                            ctx.joint, level_names, ctx.options.noise);
    const fit::FitResult r = fit::Fit(resampled, start, refit);
    if (!r.usable) {
      ++b.failed;
      continue;
    }
    m.bootstrap_params.push_back(Values(r));
  }
  auto percentile = [&](int j, Interval* interval) {
    if (static_cast<int>(m.bootstrap_params.size()) < kMinBootstrapFits) {
      interval->note = fmt::format("only {} successful bootstrap fits (need {})",
                                   m.bootstrap_params.size(), kMinBootstrapFits);
      return;
    }
    std::vector<double> v;
    for (const auto& params : m.bootstrap_params) v.push_back(params[j]);
    interval->lo = Quantile(v, 0.025);
    interval->hi = Quantile(v, 0.975);
  };
  percentile(d_index, &m.d_star.ci95_bootstrap);
  percentile(0, &m.c_star.ci95_bootstrap);
  for (size_t s = 0; s < m.sessions.size(); ++s) {
    percentile(static_cast<int>(s), &m.sessions[s].c_star.ci95_bootstrap);
  }
}

template <typename Model>
ModelFit FitModel(const Context& ctx) {
  const models::ModelInfo* info = InfoOf<Model>();
  constexpr int k = static_cast<int>(Model::kParams.size());
  constexpr bool kPeaked = models::HasOptimum<Model>();
  const std::vector<std::string> level_names = LevelNames(*info, ctx.joint, ctx.data.sessions);
  ModelFit m;
  m.name = std::string(Model::kName);
  m.formula = std::string(Model::kFormula);
  m.joint = ctx.joint;
  m.info = info;
  m.num_levels = ctx.num_levels;
  const CpData& data = ctx.data;
  m.d_star.name = kPeaked ? "d_star_mm" : "";
  m.c_star.name = level_names.front();

  const std::vector<double> weights = data.WeightsOf(data.points);
  const fit::Problem problem =
      BuildProblem<Model>(data.points, weights, data.sigma_known, ctx.num_levels, ctx.joint,
                          level_names, ctx.options.noise);
  const int p = problem.num_params();
  const int distinct = data.num_distinct_diameters();
  auto unusable = [&](std::string why) {
    m.fit.problem = std::move(why);
    m.fit.n = static_cast<int>(data.points.size());
    m.fit.p = p;
    return m;
  };
  if (distinct < k) {
    return unusable(fmt::format("{} needs at least {} distinct spot diameters, the data have {}",
                                m.name, k, distinct));
  }
  if (static_cast<int>(data.points.size()) <= p + 1) {
    return unusable(
        fmt::format("too few points: {} for {} parameters (AICc and any uncertainty need at least "
                    "p + 2 = {} points)",
                    data.points.size(), p, p + 2));
  }
  // Spot diameters no more than the curve's parameters: the curve can pass
  // through every setting's mean, so D* would follow from the assumed shape
  // rather than from the data.
  m.saturated = kPeaked && distinct <= k;

  const fit::SolverOptions used = SolveWithLoss<Model>(ctx, problem, &m);
  if (!m.fit.usable) return m;
  if constexpr (!kPeaked) {
    // A reference model: its fit and its place in the ranking are all that
    // is asked of it.
    m.c_star.value = m.fit.params[0].value;
    return m;
  }
  EstimateOptimum(ctx, problem, used, &m);
  FindOutliers(data, used, &m);
  if (ctx.options.bootstrap > 0) Bootstrap<Model>(ctx, level_names, used, &m);
  return m;
}

template <size_t I = 0>
void FitReferences(const Context& ctx, std::vector<ModelFit>* out) {
  if constexpr (I < std::tuple_size_v<models::ReferenceModelTypes>) {
    out->push_back(FitModel<std::tuple_element_t<I, models::ReferenceModelTypes>>(ctx));
    FitReferences<I + 1>(ctx, out);
  }
}

template <size_t I = 0>
void FitAll(const Context& ctx, std::vector<ModelFit>* out) {
  if constexpr (I < std::tuple_size_v<models::AllModelTypes>) {
    using Model = std::tuple_element_t<I, models::AllModelTypes>;
    if (ctx.options.model == "auto" || ctx.options.model == Model::kName) {
      out->push_back(FitModel<Model>(ctx));
    }
    FitAll<I + 1>(ctx, out);
  }
}

// The tested spot diameters' range, mm.
std::pair<double, double> TestedRange(const CpData& data) {
  double lo = kInfinity, hi = 0.0;
  for (const auto& p : data.points)
    lo = std::min(lo, p.spot_diameter_mm), hi = std::max(hi, p.spot_diameter_mm);
  return {lo, hi};
}

// Ranks the usable fits, peaked and reference alike, by AICc, and chooses the
// best: the top-ranked model, provided it has an optimum, its D* lies within
// the tested spot diameters and the design has more spot diameters than the
// model has parameters. Otherwise `best` stays empty and no_optimum_reason
// says why.
void RankAndChoose(CpFitResult* result) {
  const CpData& data = result->data;
  std::vector<ModelFit*> usable;
  for (auto& m : result->models) {
    if (m.fit.usable && std::isfinite(m.fit.aicc)) usable.push_back(&m);
  }
  std::stable_sort(usable.begin(), usable.end(),
                   [](const ModelFit* a, const ModelFit* b) { return a->fit.aicc < b->fit.aicc; });
  double weight_sum = 0.0;
  for (ModelFit* m : usable) {
    m->delta_aicc = m->fit.aicc - usable.front()->fit.aicc;
    weight_sum += std::exp(-0.5 * *m->delta_aicc);
  }
  for (size_t r = 0; r < usable.size(); ++r) {
    usable[r]->rank = static_cast<int>(r) + 1;
    usable[r]->akaike_weight = std::exp(-0.5 * *usable[r]->delta_aicc) / weight_sum;
  }
  result->rule =
      "models ranked by AICc (AIC with the small-sample correction 2p(p+1)/(n-p-1), p = fitted "
      "parameters), with the reference models without an optimum (constant, power law) among them; "
      "best = the top-ranked model when it has a peak, beats every model without one by more than "
      "2 AICc, its D* lies within the tested spot diameters and there are more spot diameters than "
      "it has parameters; BIC shown for reference";

  const auto [xmin, xmax] = TestedRange(data);
  auto inside = [&](const ModelFit& m) { return m.d_star.value >= xmin && m.d_star.value <= xmax; };
  for (const auto& m : result->models) {
    if (!m.fit.usable || !m.info->has_optimum || inside(m)) continue;
    result->warnings.push_back(
        fmt::format("{}: the optimum d_star_mm = {:.3g} lies outside the tested spot diameters "
                    "[{:g}, {:g}] (extrapolated)",
                    m.name, m.d_star.value, xmin, xmax));
  }

  if (usable.empty()) {
    result->no_optimum_reason = "no model gave a usable fit";
    return;
  }
  const ModelFit& top = *usable.front();
  const ModelFit* best_peaked = nullptr;
  for (const ModelFit* m : usable) {
    if (m->info->has_optimum) {
      best_peaked = m;
      break;
    }
  }
  if (!best_peaked) {
    const ModelFit* first = nullptr;
    for (const auto& m : result->models) {
      if (m.info->has_optimum && !first) first = &m;
    }
    result->no_optimum_reason = fmt::format(
        "no model with an optimum could be fitted{}",
        first ? fmt::format(" ({}: {})", first->name, first->fit.problem) : std::string());
    return;
  }
  if (!top.info->has_optimum) {
    result->no_optimum_reason = fmt::format(
        "no optimum within the tested range: the {} model ({}, no peak) has the lowest AICc{}",
        top.name, top.formula,
        fmt::format(", {:.3g} below the best peaked model ({})", *best_peaked->delta_aicc,
                    best_peaked->name));
    return;
  }
  if (!inside(top)) {
    result->no_optimum_reason = fmt::format(
        "no optimum within the tested range: the top-ranked model ({}) puts D* at {:.3g} mm, "
        "outside the tested spot diameters [{:g}, {:g}] mm",
        top.name, top.d_star.value, xmin, xmax);
    return;
  }
  if (top.saturated) {
    result->no_optimum_reason = fmt::format(
        "design cannot tell the shapes apart: {} spot diameters for the {}-parameter {} model, so "
        "the curve passes through the setting means and D* follows from the assumed shape; test "
        "more spot diameters",
        data.num_distinct_diameters(), top.info->num_params(), top.name);
    return;
  }
  for (const ModelFit* m : usable) {
    if (m->info->has_optimum || *m->delta_aicc > kClearSupportAicc) continue;
    result->no_optimum_reason = fmt::format(
        "no clear optimum: the {} model, without a peak, is within {:.2g} AICc of {} (a peak needs "
        "more than {:g} AICc of support over every curve without one)",
        m->name, *m->delta_aicc, top.name, kClearSupportAicc);
    return;
  }
  result->best = top.name;
}

// The quoted D* (QuotedOptimum): called once `best` is set.
void Quote(CpFitResult* result) {
  QuotedOptimum& q = result->quoted;
  if (result->best.empty()) return;
  const CpData& data = result->data;
  const auto [xmin, xmax] = TestedRange(data);
  struct Member {
    const ModelFit* m;
    double weight, log_d, log_se;
  };
  std::vector<Member> members;
  double total = 0.0;
  for (const ModelFit& m : result->models) {
    if (!m.fit.usable || m.rank == 0 || !m.info->has_optimum || m.saturated ||
        !m.d_star.standard_error)
      continue;
    if (m.d_star.value < xmin || m.d_star.value > xmax) continue;
    const double se =
        std::max(*m.d_star.standard_error, m.d_star.sandwich_standard_error.value_or(0.0));
    const double w = std::exp(-0.5 * m.delta_aicc.value_or(0.0));
    members.push_back({&m, w, std::log(m.d_star.value), se / m.d_star.value});
    total += w;
  }
  if (members.empty()) return;
  int peaked_fitted = 0;
  for (const ModelFit& m : result->models) peaked_fitted += m.info->has_optimum;
  double mean = 0.0;
  for (Member& x : members) {
    x.weight /= total;
    mean += x.weight * x.log_d;
  }
  double variance = 0.0;
  for (const Member& x : members)
    variance += x.weight * (x.log_se * x.log_se + (x.log_d - mean) * (x.log_d - mean));
  const double se = std::sqrt(variance);
  const ModelFit& best = *result->Best();
  const double t = data.sigma_known ? kNormal975 : stats::StudentTQuantile(0.975, best.fit.dof);
  q.d_star_mm = std::exp(mean);
  q.log_standard_error = se;
  q.ci95.lo = std::exp(mean - t * se);
  q.ci95.hi = std::exp(mean + t * se);
  // Every curve the data leave a real chance (kQuotedMinWeight of the
  // weight) keeps its own interval inside the quoted one: where two shapes
  // fit alike but place D* apart, the average can sit between them with an
  // interval that misses both truths.
  int spanned = 0;
  for (const Member& x : members) {
    if (x.weight < kQuotedMinWeight) continue;
    q.ci95.lo = std::min(*q.ci95.lo, std::exp(x.log_d - t * x.log_se));
    q.ci95.hi = std::max(*q.ci95.hi, std::exp(x.log_d + t * x.log_se));
    ++spanned;
  }
  // Where the best model's profile-likelihood interval reaches further (a
  // curved objective, few settings), it is taken in: the union of the two.
  const Interval& profile = best.d_star.ci95_profile;
  const bool widened =
      profile.lo && profile.hi && (*profile.lo < *q.ci95.lo || *profile.hi > *q.ci95.hi);
  if (profile.lo && profile.hi) {
    q.ci95.lo = std::min(*q.ci95.lo, *profile.lo);
    q.ci95.hi = std::max(*q.ci95.hi, *profile.hi);
  }
  std::stable_sort(members.begin(), members.end(),
                   [](const Member& a, const Member& b) { return a.weight > b.weight; });
  std::string parts;
  double lowest = kInfinity, highest = 0.0;
  for (const Member& x : members) {
    q.weights.emplace_back(x.m->name, x.weight);
    parts += fmt::format("{}{} {:.0f}%", parts.empty() ? "" : ", ", x.m->name, 100.0 * x.weight);
    if (x.weight < kQuotedRangeMinWeight) continue;
    lowest = std::min(lowest, x.m->d_star.value);
    highest = std::max(highest, x.m->d_star.value);
  }
  const bool sandwich_wider = best.d_star.sandwich_standard_error && best.d_star.standard_error &&
                              *best.d_star.sandwich_standard_error > *best.d_star.standard_error;
  q.method =
      members.size() > 1
          ? fmt::format(
                "average of {} peaked models' D* by Akaike weight ({}), with an unconditional "
                "log-scale error: each model's error plus the spread between their D*",
                members.size(), parts)
          : fmt::format("{}'s D*, on the log scale", best.name);
  if (spanned > 1) {
    q.method +=
        fmt::format(", spanning the intervals of the {} models with {:.0f}% of the weight or more",
                    spanned, 100.0 * kQuotedMinWeight);
  }
  if (widened)
    q.method += fmt::format(", widened to take in {}'s profile-likelihood interval", best.name);
  q.why =
      members.size() > 1
          ? fmt::format(
                "it allows for not knowing which curve is right (the models with {:.0f}% of the "
                "weight or more put D* from {:.3g} to {:.3g} mm){}; the best model's own interval "
                "does not",
                100.0 * kQuotedRangeMinWeight, lowest, highest,
                sandwich_wider
                    ? " and for scatter that grows with C_p (the sandwich error is wider)"
                    : "")
          : fmt::format("{}{}",
                        peaked_fitted == 1 ? "it is the one peaked model fitted"
                                           : "the other peaked models are unusable, saturated or "
                                             "place D* outside the tested range",
                        sandwich_wider ? "; the sandwich error is wider than the model-based one "
                                         "(the scatter varies with C_p), so the interval uses it"
                                       : "");
}

}  // namespace

const char* ToString(BootstrapMethod method) {
  switch (method) {
    case BootstrapMethod::kNone:
      return "none";
    case BootstrapMethod::kCases:
      return "cases";
    case BootstrapMethod::kParametric:
      return "parametric";
    case BootstrapMethod::kRows:
      return "rows";
  }
  return "unknown";
}

const char* ToString(NoiseModel noise) {
  return noise == NoiseModel::kMultiplicative ? "multiplicative" : "additive";
}

bool FromString(std::string_view name, NoiseModel* noise) {
  return FromStringIn<NoiseModel>({NoiseModel::kAdditive, NoiseModel::kMultiplicative}, name,
                                  noise);
}

bool FromString(std::string_view name, BootstrapMethod* method) {
  return FromStringIn<BootstrapMethod>({BootstrapMethod::kNone, BootstrapMethod::kCases,
                                        BootstrapMethod::kParametric, BootstrapMethod::kRows},
                                       name, method);
}

bool CpFitOptions::Validate(std::string* error) const {
  if (model != "auto" && !models::FindModel(model)) {
    *error = "unknown model '" + model + "'; expected auto or one of " + models::ModelNamesList();
    return false;
  }
  if (!(loss_scale >= 0.0) || !std::isfinite(loss_scale)) {
    *error = fmt::format("loss scale must be >= 0 (0 = automatic), got {}", loss_scale);
    return false;
  }
  if (bootstrap < 0 || bootstrap > 1000000) {
    *error = fmt::format("bootstrap must be in [0, 1000000], got {}", bootstrap);
    return false;
  }
  return true;
}

double ModelFit::EvaluateWith(const std::vector<double>& params, double spot_diameter_mm,
                              int session) const {
  std::vector<double> m(info->params.size());
  m[0] = params[std::min(session, num_levels - 1)];
  for (size_t j = 1; j < m.size(); ++j) m[j] = params[num_levels + j - 1];
  return info->evaluate(m.data(), spot_diameter_mm);
}

double ModelFit::Evaluate(double spot_diameter_mm, int session) const {
  std::vector<double> values;
  for (const auto& p : fit.params) values.push_back(p.value);
  return EvaluateWith(values, spot_diameter_mm, session);
}

const ModelFit* CpFitResult::Best() const {
  for (const auto& m : models) {
    if (m.name == best) return &m;
  }
  return nullptr;
}

const ModelFit* CpFitResult::TopRanked() const {
  for (const auto& m : models) {
    if (m.rank == 1) return &m;
  }
  return nullptr;
}

std::vector<const ModelFit*> CpFitResult::InRankOrder() const {
  std::vector<const ModelFit*> order;
  for (const ModelFit& m : models) order.push_back(&m);
  constexpr int kUnranked = 1 << 30;
  std::stable_sort(order.begin(), order.end(), [](const ModelFit* a, const ModelFit* b) {
    return (a->rank == 0 ? kUnranked : a->rank) < (b->rank == 0 ? kUnranked : b->rank);
  });
  return order;
}

CpFitResult FitCp(const CpData& data, const CpFitOptions& options) {
  std::string error;
  if (!options.Validate(&error)) throw InputError(error);
  CpFitResult result;
  result.data = data;
  result.noise = options.noise;
  result.warnings = data.warnings;
  result.flags = CheckCpData(data);
  const bool joint = options.joint && data.sessions.size() > 1;
  if (options.joint && !joint) {
    result.changed_settings.push_back({"joint", "true", "false", "the data hold one session"});
    result.warnings.push_back("--joint with a single session: fitting one curve");
  }
  if (!options.joint && data.sessions.size() > 1) {
    std::string names;
    for (const auto& s : data.sessions) names += (names.empty() ? "" : ", ") + s;
    result.warnings.push_back(
        "the data span " + std::to_string(data.sessions.size()) + " sessions (" + names +
        ") fitted as one curve; sessions with different C_p levels call for --joint");
  }
  Context ctx{data, options, joint, joint ? static_cast<int>(data.sessions.size()) : 1};
  FitAll(ctx, &result.models);
  if (result.models.empty()) throw InputError("unknown model '" + options.model + "'");
  FitReferences(ctx, &result.models);
  // The solver's changes, once each (every model's fit runs with the same
  // options), under the name the fit's options give the setting.
  for (const ModelFit& m : result.models) {
    for (fit::SettingChange c : m.fit.changed_settings) {
      if (c.setting == "sandwich_covariance") c.setting = "sandwich";
      const auto same = [&](const fit::SettingChange& d) { return d.setting == c.setting; };
      if (std::any_of(result.changed_settings.begin(), result.changed_settings.end(), same))
        continue;
      result.changed_settings.push_back(c);
      result.warnings.push_back(
          fmt::format("{}: given {}, used {} ({})", c.setting, c.given, c.used, c.why));
    }
  }

  RankAndChoose(&result);
  Quote(&result);
  return result;
}

}  // namespace stemcut::optimum
