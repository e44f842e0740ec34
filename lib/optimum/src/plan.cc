#include "stemcut/optimum/plan.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "stemcut/core/error.h"
#include "stemcut/core/random.h"
#include "stemcut/stats/order.h"

namespace stemcut::optimum {

using stats::Mad;
using stats::Median;

namespace {

// How many of the best single-spot designs are paired with each other.
constexpr int kPairedSingles = 6;

std::string Mm(double d) {
  return fmt::format("{:.3g}", d);
}

// The scatter of ln C_p of one trial around the fitted curve: the rows'
// own relative sd where published, else the robust spread (1.4826 · MAD)
// of ln(data / curve), which a few points the curve misfits (the smallest
// spots, say) do not inflate; a summary row's mean carries 1/√n of it.
double RelativeScatter(const CpData& data, const ModelFit& best) {
  std::vector<double> values;
  if (data.kind == DataKind::kSummaries && data.sigma_known) {
    for (const CpPoint& p : data.points)
      values.push_back(*p.sigma * std::sqrt(static_cast<double>(p.n)) / p.pierce_constant_mm2_s);
    return Median(values);
  }
  double n_sum = 0.0;
  for (const CpPoint& p : data.points) {
    const double curve = best.Evaluate(p.spot_diameter_mm, best.num_levels > 1 ? p.session : 0);
    if (!(curve > 0.0)) continue;
    values.push_back(std::log(p.pierce_constant_mm2_s / curve));
    n_sum += p.n;
  }
  if (values.empty()) return 0.0;
  const double mean_n = n_sum / static_cast<double>(values.size());
  return 1.4826 * Mad(values) * (data.kind == DataKind::kSummaries ? std::sqrt(mean_n) : 1.0);
}

std::vector<double> DefaultCandidates(const CpData& data) {
  std::vector<double> tested;
  for (const CpPoint& p : data.points) tested.push_back(p.spot_diameter_mm);
  std::sort(tested.begin(), tested.end());
  tested.erase(std::unique(tested.begin(), tested.end()), tested.end());
  std::vector<double> out;
  for (size_t i = 0; i < tested.size(); ++i) {
    out.push_back(tested[i]);
    // The geometric midpoint, to three significant digits: a spot the lab can set.
    if (i + 1 < tested.size())
      out.push_back(std::stod(fmt::format("{:.3g}", std::sqrt(tested[i] * tested[i + 1]))));
  }
  return out;
}

}  // namespace

bool PlanOptions::Validate(std::string* error) const {
  if (trials < 2 || trials > 1000) {
    *error = "--trials: expected 2 to 1000 new trials, got " + std::to_string(trials);
    return false;
  }
  if (simulations < 5 || simulations > 10000) {
    *error = "--simulations: expected 5 to 10000, got " + std::to_string(simulations);
    return false;
  }
  for (double d : candidate_spots_mm) {
    if (!(d > 0.0) || !std::isfinite(d)) {
      *error = fmt::format("--spots: expected positive spot diameters in mm, got {}", d);
      return false;
    }
  }
  return true;
}

Plan PlanNextTrials(const CpData& data, const CpFitOptions& fit_options,
                    const PlanOptions& options) {
  std::string error;
  if (!options.Validate(&error)) throw InputError(error);
  CpFitOptions fit = fit_options;
  fit.profile = false;  // the quoted interval without it: widths compare design to design
  fit.bootstrap = 0;
  const CpFitResult now = FitCp(data, fit);
  const ModelFit* best = now.Best();
  if (!best) throw InputError("no optimum to plan around: " + now.no_optimum_reason);

  Plan plan;
  plan.model = best->name;
  plan.d_star_mm = best->d_star.value;
  plan.relative_scatter = RelativeScatter(data, *best);
  plan.trials = options.trials;
  plan.simulations = options.simulations;
  int session = 0;
  if (!options.session.empty()) {
    const auto it = std::find(data.sessions.begin(), data.sessions.end(), options.session);
    if (it == data.sessions.end())
      throw InputError("--session: no session '" + options.session + "' in the data");
    session = static_cast<int>(it - data.sessions.begin());
  }
  plan.session = data.sessions.empty() ? "" : data.sessions[session];
  if (now.quoted.d_star_mm) plan.current_width_mm = *now.quoted.ci95.hi - *now.quoted.ci95.lo;

  std::vector<double> candidates =
      options.candidate_spots_mm.empty() ? DefaultCandidates(data) : options.candidate_spots_mm;
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());

  // The same standard normal draws for every design: simulation k, trial j.
  Random random(options.seed);
  std::vector<std::vector<double>> z(options.simulations, std::vector<double>(options.trials));
  for (auto& row : z) {
    for (double& v : row) v = random.Normal();
  }
  const int level = best->num_levels > 1 ? session : 0;
  auto score = [&](PlannedDesign* design) {
    std::vector<double> widths;
    int quoted = 0;
    for (int k = 0; k < options.simulations; ++k) {
      CpData next = data;
      int j = 0;
      for (const auto& [spot, count] : design->spots) {
        const double mean = best->Evaluate(spot, level);
        std::vector<double> values;
        // Mean-preserving: the trials average to the curve.
        const double s = plan.relative_scatter;
        for (int c = 0; c < count; ++c, ++j)
          values.push_back(mean * std::exp(s * z[k][j] - 0.5 * s * s));
        CpPoint p;
        p.spot_diameter_mm = spot;
        p.session = session;
        p.setting = static_cast<int>(next.points.size()) + 100000;  // a setting of its own
        if (data.kind == DataKind::kTrials) {
          for (size_t c = 0; c < values.size(); ++c) {
            p.pierce_constant_mm2_s = values[c];
            p.label = fmt::format("planned {} mm #{}", spot, c + 1);
            next.points.push_back(p);
          }
        } else {
          double sum = 0.0;
          for (double v : values) sum += v;
          p.pierce_constant_mm2_s = sum / static_cast<double>(values.size());
          p.n = count;
          if (data.sigma_known)
            p.sigma = plan.relative_scatter * p.pierce_constant_mm2_s /
                      std::sqrt(static_cast<double>(count));
          p.label = fmt::format("planned {} mm", spot);
          next.points.push_back(p);
        }
      }
      const CpFitResult r = FitCp(next, fit);
      if (!r.quoted.d_star_mm) continue;
      ++quoted;
      widths.push_back(*r.quoted.ci95.hi - *r.quoted.ci95.lo);
    }
    design->quoted_share = static_cast<double>(quoted) / options.simulations;
    // A design whose refits mostly quote no optimum is no improvement.
    if (quoted * 2 > options.simulations) design->median_width_mm = Median(widths);
  };

  std::vector<PlannedDesign> singles;
  for (double d : candidates) {
    PlannedDesign s{"all at " + Mm(d) + " mm", {{d, options.trials}}, std::nullopt, 0.0};
    score(&s);
    singles.push_back(s);
  }
  auto narrower = [](const PlannedDesign& a, const PlannedDesign& b) {
    if (a.median_width_mm.has_value() != b.median_width_mm.has_value())
      return a.median_width_mm.has_value();
    return a.median_width_mm && *a.median_width_mm < *b.median_width_mm;
  };
  std::vector<PlannedDesign> designs = singles;
  std::stable_sort(singles.begin(), singles.end(), narrower);
  const int paired = std::min<int>(kPairedSingles, static_cast<int>(singles.size()));
  for (int a = 0; a < paired; ++a) {
    for (int b = a + 1; b < paired; ++b) {
      const double lo = std::min(singles[a].spots[0].first, singles[b].spots[0].first);
      const double hi = std::max(singles[a].spots[0].first, singles[b].spots[0].first);
      PlannedDesign d{"half at " + Mm(lo) + " and " + Mm(hi) + " mm",
                      {{lo, options.trials / 2}, {hi, options.trials - options.trials / 2}},
                      std::nullopt,
                      0.0};
      score(&d);
      designs.push_back(d);
    }
  }
  PlannedDesign even{"even over the candidates", {}, std::nullopt, 0.0};
  for (size_t i = 0; i < candidates.size(); ++i) {
    const int count =
        options.trials / static_cast<int>(candidates.size()) +
        (static_cast<int>(i) < options.trials % static_cast<int>(candidates.size()) ? 1 : 0);
    if (count > 0) even.spots.push_back({candidates[i], count});
  }
  score(&even);
  designs.push_back(even);
  std::stable_sort(designs.begin(), designs.end(), narrower);
  plan.designs = designs;
  return plan;
}

std::string PlanTemplateCsv(const PlannedDesign& design, const std::string& session) {
  std::string out = "trial_id,session,experiment,spot_diameter_mm,stem_diameter_mm,pierce_time_s\n";
  int id = 0;
  for (const auto& [spot, count] : design.spots) {
    for (int c = 0; c < count; ++c)
      out += fmt::format("next{:03d},{},spot_fine,{},,\n", ++id, session, spot);
  }
  return out;
}

}  // namespace stemcut::optimum
