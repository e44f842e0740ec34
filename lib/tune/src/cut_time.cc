#include "stemcut/tune/cut_time.h"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "stemcut/stats/distributions.h"

namespace stemcut::tune {
namespace {

double Area(double stem_diameter_mm) {
  return std::numbers::pi * stem_diameter_mm * stem_diameter_mm / 4.0;
}

}  // namespace

std::vector<CutPoint> CollectCutPoints(const TrialSet& set) {
  std::vector<CutPoint> points;
  for (const Trial& t : set.trials) {
    if (!t.cut_time_s) continue;
    points.push_back({t.trial_id, t.spot_diameter_mm, t.stem_diameter_mm, *t.cut_time_s, 1});
  }
  for (const SummaryRow& s : set.summaries) {
    const auto& tc = s.mean[Index(Quantity::kCutTime)];
    const auto& stem = s.mean[Index(Quantity::kStemDiameter)];
    if (!tc || !stem) continue;
    points.push_back({s.where.ToString(), s.spot_diameter_mm, stem->value, tc->value, s.n});
  }
  return points;
}

double CutTimeModel::Predict(double stem_diameter_mm, double cp_mm2_s) const {
  return k * Area(stem_diameter_mm) / cp_mm2_s;
}

double CutTimeModel::PredictUpper95(double stem_diameter_mm, double cp_mm2_s) const {
  return Predict(stem_diameter_mm, cp_mm2_s) *
         std::exp(t_quantile * log_sd * std::sqrt(1.0 + 1.0 / trials));
}

CutTimeModel FitCutTime(const std::vector<CutPoint>& points,
                        const std::function<double(double)>& cp_of_spot) {
  CutTimeModel m;
  m.points = static_cast<int>(points.size());
  if (m.points < 2) {
    m.problem =
        fmt::format("needs at least 2 cut points for a prediction interval, has {}", m.points);
    return m;
  }
  std::vector<double> y(points.size()), log_a(points.size());
  double wsum = 0.0, wy = 0.0;
  for (size_t i = 0; i < points.size(); ++i) {
    const double cp = cp_of_spot(points[i].spot_diameter_mm);
    if (!(cp > 0.0)) {
      m.problem = fmt::format("the C_p curve is not positive at {} mm ({})",
                              points[i].spot_diameter_mm, points[i].label);
      return m;
    }
    log_a[i] = std::log(Area(points[i].stem_diameter_mm) / cp);
    y[i] = std::log(points[i].cut_time_s) - log_a[i];
    wsum += points[i].n;
    wy += points[i].n * y[i];
    m.trials += points[i].n;
  }
  const double log_k = wy / wsum;
  m.k = std::exp(log_k);
  double ss = 0.0, ss_tot = 0.0, rel = 0.0, mean_log_t = 0.0;
  for (size_t i = 0; i < points.size(); ++i)
    mean_log_t += points[i].n * std::log(points[i].cut_time_s) / wsum;
  for (size_t i = 0; i < points.size(); ++i) {
    const double r = y[i] - log_k;
    ss += points[i].n * r * r;
    const double lt = std::log(points[i].cut_time_s) - mean_log_t;
    ss_tot += points[i].n * lt * lt;
    CutPointFit f{points[i],
                  m.Predict(points[i].stem_diameter_mm, cp_of_spot(points[i].spot_diameter_mm)),
                  0.0};
    f.ratio = points[i].cut_time_s / f.predicted_s;
    rel += points[i].n * (f.ratio - 1.0) * (f.ratio - 1.0);
    m.residuals.push_back(f);
  }
  m.log_sd = std::sqrt(ss / (m.points - 1));
  m.r2_log = ss_tot > 0.0 ? 1.0 - ss / ss_tot : 0.0;
  m.rms_relative_error = std::sqrt(rel / wsum);
  m.t_quantile = stats::StudentTQuantile(0.975, m.points - 1);
  m.usable = true;
  return m;
}

}  // namespace stemcut::tune
