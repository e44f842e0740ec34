#include "stemcut/analysis/lateral.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "stemcut/stats/descriptive.h"

namespace stemcut {
namespace {

struct Point {
  double speed;
  double velocity;
};

struct Collected {
  std::string session;
  double spot = 0.0;
  bool per_trial = false;
  std::vector<Point> points;
  std::vector<stats::GroupMoments> speed_groups;  // ANOVA input
  std::string anova_missing;                      // why speed_groups is incomplete
};

std::string PValue(double p) {
  return p < 1e-4 ? "< 0.0001" : fmt::format("= {:.3g}", p);
}

std::string Verdict(const LateralGroup& g, double alpha) {
  const std::string where = fmt::format("spot {} mm ({})", g.spot_diameter_mm, g.session);
  if (g.n_speeds < 2) {
    return fmt::format("{}: only one lateral speed ({} mm/s), so no speed effect can be estimated",
                       where, g.lateral_speed_min_mm_s);
  }
  std::string line = where + ": ";
  const std::string what = g.per_trial
                               ? fmt::format("{} trials at {} speeds", g.n_points, g.n_speeds)
                               : fmt::format("{} published means", g.n_points);
  if (g.regression.valid) {
    const bool significant = g.regression.p_value < alpha;
    line += fmt::format(
        "slope of cut velocity on lateral speed {:.3g} (95% CI [{:.3g}, {:.3g}]), p {} over {} "
        "({}-{} mm/s): {} at alpha = {}",
        g.regression.slope, g.regression.slope_ci95_lo, g.regression.slope_ci95_hi,
        PValue(g.regression.p_value), what, g.lateral_speed_min_mm_s, g.lateral_speed_max_mm_s,
        significant ? "a significant linear effect" : "no significant linear effect", alpha);
    // What the data support in units a user can act on: the largest change
    // across the tested range that the slope's CI allows.
    const double range = g.lateral_speed_max_mm_s - g.lateral_speed_min_mm_s;
    const double bound = range * std::max(std::abs(g.regression.slope_ci95_lo),
                                          std::abs(g.regression.slope_ci95_hi));
    line += fmt::format(
        " (over the tested range the CI allows a change of at most {:.2g} mm/s, {:.0f}% of the "
        "mean {:.3g} mm/s)",
        bound, 100.0 * bound / g.cut_velocity_mean_mm_s, g.cut_velocity_mean_mm_s);
  } else {
    line += "no regression (" + g.regression.reason + ")";
  }
  if (g.anova.valid) {
    line += fmt::format("; one-way ANOVA across speeds F({:g}, {:g}) = {:.3g}, p {}: {}",
                        g.anova.df_between, g.anova.df_within, g.anova.f, PValue(g.anova.p_value),
                        g.anova.p_value < alpha ? "speeds differ" : "no significant difference");
  } else {
    line += "; " + g.anova.reason;
  }
  return line;
}

}  // namespace

bool LateralOptions::Validate(std::string* error) const {
  if (!(alpha > 0.0 && alpha < 1.0)) {
    *error = fmt::format("alpha must be in (0, 1), got {}", alpha);
    return false;
  }
  return true;
}

LateralResult AnalyzeLateral(const TrialSet& set, const LateralOptions& options) {
  LateralResult result;
  result.alpha = options.alpha;

  // Collect points per (session, spot), per-trial data first.
  std::vector<Collected> collected;
  std::map<std::pair<std::string, double>, size_t> index;
  auto slot = [&](const std::string& session, double spot, bool per_trial) -> Collected& {
    auto [it, inserted] = index.emplace(std::make_pair(session, spot), collected.size());
    if (inserted) collected.push_back({session, spot, per_trial, {}, {}, {}});
    return collected[it->second];
  };
  for (const Trial& t : set.trials) {
    if (!t.lateral_speed_mm_s || !t.cut_time_s) continue;
    Collected& c = slot(t.session, t.spot_diameter_mm, true);
    c.points.push_back({*t.lateral_speed_mm_s, t.stem_diameter_mm / *t.cut_time_s});
  }
  for (const SummaryRow& s : set.summaries) {
    if (!s.lateral_speed_mm_s) continue;
    std::optional<double> vc;
    if (const auto& published = s.mean[Index(Quantity::kCutVelocity)]) {
      vc = published->value;
    } else if (s.mean[Index(Quantity::kCutTime)]) {
      vc = s.mean[Index(Quantity::kStemDiameter)]->value / s.mean[Index(Quantity::kCutTime)]->value;
    }
    if (!vc) continue;
    Collected& c = slot(s.session, s.spot_diameter_mm, false);
    if (c.per_trial) continue;  // per-trial data of the same group take precedence
    c.points.push_back({*s.lateral_speed_mm_s, *vc});
    if (const auto sd = s.sd[Index(Quantity::kCutVelocity)]) {
      c.speed_groups.push_back({s.n, *vc, *sd});
    } else if (c.anova_missing.empty()) {
      c.anova_missing = fmt::format(
          "a one-way ANOVA across speeds needs the per-trial values (or the sd of {} per row); "
          "this table gives means of n = {} trials only",
          col::kCutVelocity, s.n);
    }
  }

  for (Collected& c : collected) {
    if (c.points.empty()) continue;
    LateralGroup g;
    g.session = c.session;
    g.spot_diameter_mm = c.spot;
    g.per_trial = c.per_trial;
    g.n_points = static_cast<int>(c.points.size());
    std::vector<double> x, y;
    std::map<double, std::vector<double>> by_speed;
    for (const Point& p : c.points) {
      x.push_back(p.speed);
      y.push_back(p.velocity);
      by_speed[p.speed].push_back(p.velocity);
    }
    g.n_speeds = static_cast<int>(by_speed.size());
    g.lateral_speed_min_mm_s = by_speed.begin()->first;
    g.lateral_speed_max_mm_s = by_speed.rbegin()->first;
    g.cut_velocity_mean_mm_s = stats::Mean(y);
    if (g.n_speeds >= 2) {
      g.regression = stats::FitLine(x, y);
    } else {
      g.regression.n = g.n_points;
      g.regression.reason = "only one lateral speed";
    }
    if (c.per_trial) {
      c.speed_groups.clear();
      for (const auto& [speed, values] : by_speed)
        c.speed_groups.push_back(stats::MomentsOf(values));
    }
    if (g.n_speeds < 2) {
      g.anova.reason = "no ANOVA (one speed)";
    } else if (!c.anova_missing.empty()) {
      g.anova.reason = c.anova_missing;
    } else {
      g.anova = stats::OneWayAnova(c.speed_groups);
      if (!g.anova.valid) g.anova.reason = "no ANOVA (" + g.anova.reason + ")";
    }
    g.verdict = Verdict(g, options.alpha);
    if (!result.verdict.empty()) result.verdict += '\n';
    result.verdict += g.verdict;
    result.groups.push_back(std::move(g));
  }
  // Spot diameters compared at a lateral speed they share.
  for (size_t i = 0; i < collected.size(); ++i) {
    for (size_t j = i + 1; j < collected.size(); ++j) {
      const Collected& a = collected[i];
      const Collected& b = collected[j];
      if (a.session != b.session) continue;
      for (const Point& pa : a.points) {
        for (const Point& pb : b.points) {
          if (pa.speed != pb.speed || a.per_trial || b.per_trial) continue;
          const bool b_faster = pb.velocity > pa.velocity;
          result.verdict += fmt::format(
              "\nat {} mm/s ({}): spot {} mm cuts {:.2g}x as fast as spot {} mm ({:.3g} vs {:.3g} "
              "mm/s, means only, no test)",
              pa.speed, a.session, b_faster ? b.spot : a.spot,
              b_faster ? pb.velocity / pa.velocity : pa.velocity / pb.velocity,
              b_faster ? a.spot : b.spot, b_faster ? pb.velocity : pa.velocity,
              b_faster ? pa.velocity : pb.velocity);
        }
      }
    }
  }
  if (result.groups.empty()) {
    result.verdict = "no cut trials with a lateral speed: nothing to analyse";
  }
  return result;
}

}  // namespace stemcut
