#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "stemcut/fit/solver.h"

namespace stemcut::fit {

std::string FitResult::BriefReport() const {
  std::string out =
      fmt::format("{} after {} iterations, n = {}, p = {}, chi2 = {:.6g}, AICc = {:.4g}",
                  termination.empty() ? "NOT RUN" : termination, iterations, n, p, chi2, aicc);
  for (const auto& e : params) {
    out += fmt::format("; {} = {:.6g}", e.name, e.value);
    if (e.standard_error) out += fmt::format(" ± {:.3g}", *e.standard_error);
    if (e.fixed) out += " (fixed)";
  }
  if (!usable) out += "; NOT USABLE: " + problem;
  return out;
}

std::string GivenUsedReport(const std::vector<SettingChange>& changes, std::string_view title) {
  if (changes.empty()) return "";
  size_t setting = 7, given = 5, used = 4;
  for (const SettingChange& c : changes) {
    setting = std::max(setting, c.setting.size());
    given = std::max(given, c.given.size());
    used = std::max(used, c.used.size());
  }
  std::string out = fmt::format("{}\n    {:<{}}  {:<{}}  {:<{}}  why\n", title, "setting", setting,
                                "Given", given, "Used", used);
  for (const SettingChange& c : changes) {
    out += fmt::format("    {:<{}}  {:<{}}  {:<{}}  {}\n", c.setting, setting, c.given, given,
                       c.used, used, c.why);
  }
  return out;
}

std::string FitResult::StderrBasis() const {
  if (robust) return "M-estimator sandwich A^-1 B A^-1 n/(n-p) of the robust loss";
  if (sandwich) return "sandwich A^-1 B A^-1 n/(n-p) (heteroscedasticity-robust, HC1)";
  if (sigma_known) return "from the given sigma (not rescaled)";
  return "scaled by the residual variance chi2/dof (sigma unknown)";
}

std::string FitResult::FullReport() const {
  std::string out = "[[Fit Statistics]]\n";
  out +=
      fmt::format("    termination        = {}\n", termination.empty() ? "NOT RUN" : termination);
  out += fmt::format("    solver message     = {}\n", message);
  out += fmt::format("    usable             = {}\n", usable ? "yes" : "no: " + problem);
  out += fmt::format("    iterations         = {}\n", iterations);
  if (num_starts > 1) out += fmt::format("    starts             = {}\n", num_starts);
  out += fmt::format("    data points        = {}\n", n);
  out += fmt::format("    variables          = {}\n", p);
  out += fmt::format("    degrees of freedom = {}\n", dof);
  out += fmt::format("    chi-square         = {:.8g}\n", chi2);
  out += fmt::format("    reduced chi-square = {:.8g}\n", reduced_chi2);
  out += fmt::format("    rmse               = {:.8g}\n", rmse);
  out += fmt::format("    R-squared          = {:.8g}\n", r2);
  out += fmt::format("    Akaike info crit   = {:.6g}\n", aic);
  out += fmt::format("    AICc               = {:.6g}\n", aicc);
  out += fmt::format("    Bayesian info crit = {:.6g}\n", bic);
  out += fmt::format("    standard errors    = {}\n", StderrBasis());
  out += GivenUsedReport(changed_settings, "[[Settings changed]]");
  out += "[[Variables]]\n";
  for (const auto& e : params) {
    out += fmt::format("    {}: {:.8g}", e.name, e.value);
    if (e.fixed) {
      out += " (fixed)\n";
      continue;
    }
    if (e.standard_error) {
      out += fmt::format(" +/- {:.6g}", *e.standard_error);
      if (e.value != 0.0)
        out += fmt::format(" ({:.2f}%)", 100.0 * *e.standard_error / std::abs(e.value));
    } else {
      out += " +/- (unknown)";
    }
    out += fmt::format(" (init = {:.6g})\n", e.initial);
  }
  if (!correlation.empty()) {
    std::string lines;
    const size_t np = params.size();
    for (size_t i = 0; i < np; ++i) {
      for (size_t j = i + 1; j < np; ++j) {
        const double c = correlation[i * np + j];
        if (std::abs(c) > 0.1) {
          lines += fmt::format("    C({}, {}) = {:+.4f}\n", params[i].name, params[j].name, c);
        }
      }
    }
    out += "[[Correlations]] (unreported correlations are < 0.100)\n" + lines;
  }
  return out;
}

}  // namespace stemcut::fit
