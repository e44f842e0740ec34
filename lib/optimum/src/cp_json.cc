#include <fmt/format.h>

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

json FitJson(const CpFitResult& result, const CpFitOptions& options,
             const std::vector<std::string>& inputs) {
  json j;
  j["schema"] = kFitSchema;
  j["inputs"] = inputs;
  j["options"] = {{"model", options.model},           {"loss", fit::ToString(options.loss)},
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
  j["warnings"] = result.warnings;
  json models = json::array();
  for (const ModelFit& m : result.models) {
    const fit::FitResult& f = m.fit;
    json o;
    o["name"] = m.name;
    o["formula"] = m.formula;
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
    o["chi2"] = f.chi2;
    o["reduced_chi2"] = f.reduced_chi2;
    o["rmse"] = f.rmse;
    o["r2"] = f.r2;
    o["aic"] = f.aic;
    o["aicc"] = f.aicc;
    o["bic"] = f.bic;
    o["delta_aicc"] = Opt(m.delta_aicc);
    o["akaike_weight"] = Opt(m.akaike_weight);
    o["stderr_basis"] = f.sigma_known ? "sigma as given" : "scaled by chi2/dof (sigma unknown)";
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
    if (f.usable) {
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
      "C_p(D) fit: {} points ({}) at {} spot diameters, sessions {}; weighting {}, sigma {}\n",
      d.points.size(), ToString(d.kind), d.num_distinct_diameters(), sessions, d.weighting,
      d.sigma_known ? "known" : "unknown (errors scaled by chi2/dof)");
  out += "Rule: " + result.rule + "\n\n";
  out += fmt::format("{:>4}  {:<10} {:>3} {:>3} {:>11} {:>9} {:>7} {:>7} {:>9}  {:<12} {}\n",
                     "rank", "model", "n", "p", "chi2", "AICc", "dAICc", "weight", "BIC",
                     "d_star_mm", "c_star_mm2_s");
  for (const ModelFit& m : result.models) {
    const fit::FitResult& f = m.fit;
    if (!f.usable) {
      out += fmt::format("{:>4}  {:<10} {:>3} {:>3}  not usable: {}\n", "-", m.name, f.n, f.p,
                         f.problem);
      continue;
    }
    out += fmt::format(
        "{:>4}  {:<10} {:>3} {:>3} {:>11.5g} {:>9.4g} {:>7.3g} {:>7.3f} {:>9.4g}  {:<12.4g} "
        "{:.4g}\n",
        m.rank, m.name, f.n, f.p, f.chi2, f.aicc, m.delta_aicc.value_or(0.0),
        m.akaike_weight.value_or(0.0), f.bic, m.d_star.value, m.c_star.value);
  }
  const ModelFit* best = result.Best();
  if (best) {
    out += fmt::format("\nBest: {} ({})\n", best->name, best->formula);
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
  } else {
    out += "\nNo usable fit.\n";
  }
  for (const auto& w : result.warnings) out += "warning: " + w + "\n";
  return out;
}

}  // namespace stemcut::optimum
