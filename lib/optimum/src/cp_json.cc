#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "stemcut/optimum/cp_report.h"

namespace stemcut::optimum {
namespace {

using nlohmann::json;

json Opt(const std::optional<double>& v) {
  return v ? json(*v) : json(nullptr);
}

json IntervalJson(const Interval& i) {
  return json::array({Opt(i.lo), Opt(i.hi)});
}

json EstimateJson(const Estimate& e) {
  json j;
  j["parameter"] = e.name;
  j["value"] = e.value;
  j["stderr"] = Opt(e.standard_error);
  j["stderr_sandwich"] = Opt(e.sandwich_standard_error);
  j["ci95"] = IntervalJson(e.ci95);
  j["ci95_bootstrap"] = IntervalJson(e.ci95_bootstrap);
  j["ci95_profile"] = IntervalJson(e.ci95_profile);
  json notes = json::object();
  if (!e.ci95.note.empty()) notes["ci95"] = e.ci95.note;
  if (!e.ci95_bootstrap.note.empty()) notes["ci95_bootstrap"] = e.ci95_bootstrap.note;
  if (!e.ci95_profile.note.empty()) notes["ci95_profile"] = e.ci95_profile.note;
  j["notes"] = notes;
  return j;
}

std::string IntervalText(const Interval& i) {
  if (!i.lo && !i.hi) return i.note.empty() ? "-" : "(" + i.note + ")";
  std::string out = "[" + (i.lo ? fmt::format("{:.4g}", *i.lo) : std::string("-inf")) + ", " +
                    (i.hi ? fmt::format("{:.4g}", *i.hi) : std::string("+inf")) + "]";
  if (!i.note.empty()) out += " (" + i.note + ")";
  return out;
}

std::string EstimateText(const Estimate& e, const BootstrapSummary& b) {
  std::string out = fmt::format("  {} = {:.5g}", e.name, e.value);
  if (e.standard_error) out += fmt::format(" ± {:.3g}", *e.standard_error);
  out += "\n    95% CI, covariance: " + IntervalText(e.ci95) + "\n";
  out += "    95% CI, profile:    " + IntervalText(e.ci95_profile) + "\n";
  if (b.requested > 0) {
    out += fmt::format(
        "    95% CI, bootstrap:  {} ({} resampling, {} of {} refits failed, seed {})\n",
        IntervalText(e.ci95_bootstrap), ToString(b.method), b.failed, b.requested, b.seed);
  }
  return out;
}

}  // namespace

json FlagsJson(const std::vector<DataFlag>& flags) {
  json out = json::array();
  for (const DataFlag& f : flags) {
    out.push_back({{"check", f.key()}, {"item", f.item}, {"detail", f.detail}});
  }
  return out;
}

std::string FlagsText(const std::vector<DataFlag>& flags) {
  if (flags.empty()) return "";
  std::string out = fmt::format("Data flags ({}; the fit keeps every point):\n", flags.size());
  for (const DataFlag& f : flags) out += "  " + f.Text() + "\n";
  return out;
}

json FitJson(const CpFitResult& result, const CpFitOptions& options,
             const std::vector<std::string>& inputs) {
  json j;
  j["schema"] = kFitSchema;
  j["inputs"] = inputs;
  j["options"] = {{"model", options.model},           {"noise", ToString(options.noise)},
                  {"sandwich", options.sandwich},     {"loss", fit::ToString(options.loss)},
                  {"loss_scale", options.loss_scale}, {"joint", options.joint},
                  {"bootstrap", options.bootstrap},   {"seed", options.seed},
                  {"profile", options.profile}};
  const CpData& d = result.data;
  j["data"] = {{"kind", ToString(d.kind)},
               {"n_points", d.points.size()},
               {"n_diameters", d.num_distinct_diameters()},
               {"sessions", d.sessions},
               {"weighting", d.weighting},
               {"sigma_known", d.sigma_known}};
  j["rule"] = result.rule;
  j["best"] = result.best.empty() ? json(nullptr) : json(result.best);
  j["reason"] = result.best.empty() ? json(result.no_optimum_reason) : json(nullptr);
  const QuotedOptimum& q = result.quoted;
  if (q.d_star_mm) {
    json weights = json::object();
    for (const auto& [name, w] : q.weights) weights[name] = w;
    j["quoted"] = {{"d_star_mm", *q.d_star_mm},
                   {"ci95", IntervalJson(q.ci95)},
                   {"log_standard_error", Opt(q.log_standard_error)},
                   {"weights", weights},
                   {"method", q.method},
                   {"why", q.why}};
  } else {
    j["quoted"] = nullptr;
  }
  j["warnings"] = result.warnings;
  json changed = json::array();
  for (const fit::SettingChange& c : result.changed_settings) {
    changed.push_back(
        {{"setting", c.setting}, {"given", c.given}, {"used", c.used}, {"why", c.why}});
  }
  j["settings_changed"] = changed;
  j["flags"] = FlagsJson(result.flags);
  json models = json::array();
  for (const ModelFit& m : result.models) {
    const fit::FitResult& f = m.fit;
    json o;
    o["name"] = m.name;
    o["formula"] = m.formula;
    o["has_optimum"] = m.info->has_optimum;
    o["saturated"] = m.saturated;
    o["joint"] = m.joint;
    o["usable"] = f.usable;
    o["problem"] = f.usable ? json(nullptr) : json(f.problem);
    o["rank"] = m.rank;
    o["termination"] = f.termination;
    o["message"] = f.message;
    o["iterations"] = f.iterations;
    o["starts"] = f.num_starts;
    o["n"] = f.n;
    o["p"] = f.p;
    o["dof"] = f.dof;
    // An unusable fit has no statistics to report: null, never a stale 0.
    auto stat = [&](double v) { return f.usable && std::isfinite(v) ? json(v) : json(nullptr); };
    o["chi2"] = stat(f.chi2);
    o["reduced_chi2"] = stat(f.reduced_chi2);
    o["rmse"] = stat(f.rmse);
    o["r2"] = stat(f.r2);
    o["aic"] = stat(f.aic);
    o["aicc"] = stat(f.aicc);
    o["bic"] = stat(f.bic);
    o["delta_aicc"] = Opt(m.delta_aicc);
    o["akaike_weight"] = Opt(m.akaike_weight);
    o["stderr_basis"] = f.StderrBasis();
    json params = json::object();
    json correlation = json::object();
    for (size_t a = 0; a < f.params.size(); ++a) {
      params[f.params[a].name] = {{"value", f.params[a].value},
                                  {"stderr", Opt(f.params[a].standard_error)},
                                  {"initial", f.params[a].initial}};
      if (!f.correlation.empty()) {
        json row = json::object();
        for (size_t b = 0; b < f.params.size(); ++b) {
          row[f.params[b].name] = f.correlation[a * f.params.size() + b];
        }
        correlation[f.params[a].name] = row;
      }
    }
    o["params"] = params;
    o["correlation"] = correlation;
    if (f.usable && m.info->has_optimum) {
      o["optimum"] = {{"spot_diameter_mm", EstimateJson(m.d_star)},
                      {"pierce_constant_mm2_s", EstimateJson(m.c_star)}};
    } else {
      o["optimum"] = nullptr;
    }
    json sessions = json::array();
    for (const SessionLevel& s : m.sessions) {
      sessions.push_back({{"session", s.session},
                          {"pierce_constant_mm2_s", EstimateJson(s.c_star)},
                          {"factor", s.factor},
                          {"factor_stderr", Opt(s.factor_se)}});
    }
    o["sessions"] = sessions;
    o["bootstrap"] = {{"method", ToString(m.bootstrap.method)},
                      {"requested", m.bootstrap.requested},
                      {"failed", m.bootstrap.failed},
                      {"seed", m.bootstrap.seed}};
    o["loss_scale"] = options.loss == fit::LossType::kNone ? json(nullptr) : json(m.loss_scale);
    json outliers = json::array();
    for (const Outlier& x : m.outliers) {
      outliers.push_back({{"label", x.label},
                          {"spot_diameter_mm", x.spot_diameter_mm},
                          {"pierce_constant_mm2_s", x.pierce_constant_mm2_s},
                          {"residual", x.residual},
                          {"loss_weight", x.loss_weight}});
    }
    o["outliers"] = outliers;
    // The best model's bootstrap refits, for placements that average over
    // them (stemcut tune --objective expected_worst_case).
    if (m.name == result.best && !m.bootstrap_params.empty()) {
      json order = json::array();
      for (const auto& p : f.params) order.push_back(p.name);
      o["bootstrap_param_order"] = order;
      o["bootstrap_params"] = m.bootstrap_params;
    }
    models.push_back(o);
  }
  j["models"] = models;
  return j;
}

std::string FitText(const CpFitResult& result) {
  const CpData& d = result.data;
  std::string sessions;
  for (const auto& s : d.sessions) sessions += (sessions.empty() ? "" : ", ") + s;
  std::string out = fmt::format(
      "C_p(D) fit: {} points ({}) at {} spot diameters, sessions {}; {} noise (residuals {}); "
      "weighting {}, sigma {}\n",
      d.points.size(), ToString(d.kind), d.num_distinct_diameters(), sessions,
      ToString(result.noise),
      result.noise == NoiseModel::kMultiplicative ? "ln C_p - ln f(D)" : "C_p - f(D)", d.weighting,
      d.sigma_known ? "known" : "unknown (errors scaled by chi2/dof)");
  out += "Rule: " + result.rule + "\n";
  out += FlagsText(result.flags) + "\n";
  out += fmt::format("{:>4}  {:<10} {:>3} {:>3} {:>11} {:>9} {:>7} {:>7} {:>9}  {:<12} {}\n",
                     "rank", "model", "n", "p", "chi2", "AICc", "dAICc", "weight", "BIC",
                     "d_star_mm", "c_star_mm2_s");
  for (const ModelFit* mp : result.InRankOrder()) {
    const ModelFit& m = *mp;
    const fit::FitResult& f = m.fit;
    if (!f.usable || m.rank == 0) {
      out += fmt::format("{:>4}  {:<10} {:>3} {:>3}  not usable: {}\n", "-", m.name, f.n, f.p,
                         f.problem);
      continue;
    }
    const std::string d_star =
        m.info->has_optimum ? fmt::format("{:.4g}{}", m.d_star.value, m.saturated ? " (sat.)" : "")
                            : std::string("no peak");
    out += fmt::format(
        "{:>4}  {:<10} {:>3} {:>3} {:>11.5g} {:>9.4g} {:>7.3g} {:>7.3f} {:>9.4g}  {:<12} {:.4g}\n",
        m.rank, m.name, f.n, f.p, f.chi2, f.aicc, m.delta_aicc.value_or(0.0),
        m.akaike_weight.value_or(0.0), f.bic, d_star, m.c_star.value);
  }
  const ModelFit* best = result.Best();
  if (!best) out += "\nNo optimum: " + result.no_optimum_reason + "\n";
  if (best) {
    out += fmt::format("\nBest: {} ({})\n", best->name, best->formula);
    if (const QuotedOptimum& q = result.quoted; q.d_star_mm) {
      out += fmt::format("Quote: D* = {:.4g} mm, 95% CI [{:.4g}, {:.4g}] mm: {}. Why: {}.\n",
                         *q.d_star_mm, q.ci95.lo.value_or(NAN), q.ci95.hi.value_or(NAN), q.method,
                         q.why);
    }
    out += "Optimum:\n" + EstimateText(best->d_star, best->bootstrap);
    if (best->sessions.empty()) {
      out += EstimateText(best->c_star, best->bootstrap);
    } else {
      for (const SessionLevel& s : best->sessions) {
        out += EstimateText(s.c_star, best->bootstrap);
        out +=
            fmt::format("    level factor vs {}: {:.4g}", best->sessions.front().session, s.factor);
        if (s.factor_se) out += fmt::format(" ± {:.3g}", *s.factor_se);
        out += "\n";
      }
    }
    if (!best->outliers.empty()) {
      out += fmt::format("Outlying points (robust loss weight < 0.5, scale {:.4g}):\n",
                         best->loss_scale);
      for (const Outlier& x : best->outliers) {
        out +=
            fmt::format("  {}: spot {} mm, C_p {:.4g}, residual {:+.4g}, weight {:.2f}\n", x.label,
                        x.spot_diameter_mm, x.pierce_constant_mm2_s, x.residual, x.loss_weight);
      }
    }
    out += "\n" + best->fit.FullReport();
  }
  out += fit::GivenUsedReport(result.changed_settings, "Settings changed:");
  for (const auto& w : result.warnings) out += "warning: " + w + "\n";
  return out;
}

}  // namespace stemcut::optimum
