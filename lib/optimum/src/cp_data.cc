#include "stemcut/optimum/cp_data.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "stemcut/core/error.h"
#include "robust.h"

namespace stemcut::optimum {
namespace {

bool Wanted(const CpDataOptions& o, Experiment e, const std::string& session) {
  if (std::find(o.experiments.begin(), o.experiments.end(), e) == o.experiments.end()) return false;
  return o.sessions.empty() ||
         std::find(o.sessions.begin(), o.sessions.end(), session) != o.sessions.end();
}

}  // namespace

const char* ToString(DataKind kind) {
  return kind == DataKind::kTrials ? "trials" : "summaries";
}

int CpData::num_distinct_diameters() const {
  std::set<double> d;
  for (const auto& p : points) d.insert(p.spot_diameter_mm);
  return static_cast<int>(d.size());
}

std::vector<double> CpData::WeightsOf(const std::vector<CpPoint>& sample) const {
  std::vector<double> w;
  if (weighting == "none") return w;
  for (const auto& p : sample) {
    w.push_back(p.sigma ? 1.0 / *p.sigma : std::sqrt(static_cast<double>(p.n)));
  }
  return w;
}

CpData CollectCpData(const TrialSet& set, const CpDataOptions& options) {
  CpData data;
  std::map<std::string, int> session_index;
  std::map<std::pair<int, double>, int> setting_index;
  auto index_of = [&](const std::string& session, double spot, int* setting) {
    auto [it, inserted] = session_index.emplace(session, static_cast<int>(data.sessions.size()));
    if (inserted) data.sessions.push_back(session);
    auto [st, st_inserted] = setting_index.emplace(std::make_pair(it->second, spot),
                                                   static_cast<int>(setting_index.size()));
    (void)st_inserted;
    *setting = st->second;
    return it->second;
  };

  int trials = 0;
  for (const Trial& t : set.trials) {
    if (!Wanted(options, t.experiment, t.session) || !t.pierce_time_s) continue;
    CpPoint p;
    p.spot_diameter_mm = t.spot_diameter_mm;
    p.pierce_constant_mm2_s = *Derive(t).pierce_constant_mm2_s;
    p.label = t.trial_id;
    p.session = index_of(t.session, t.spot_diameter_mm, &p.setting);
    data.points.push_back(p);
    ++trials;
  }
  int summaries = 0;
  int with_sd = 0;
  std::vector<CpPoint> rows;
  for (const SummaryRow& s : set.summaries) {
    if (!Wanted(options, s.experiment, s.session)) continue;
    const auto& published = s.mean[Index(Quantity::kPierceConstant)];
    const auto& stem = s.mean[Index(Quantity::kStemDiameter)];
    const auto& tp = s.mean[Index(Quantity::kPierceTime)];
    const auto& vp = s.mean[Index(Quantity::kPierceVelocity)];
    CpPoint p;
    if (published) {
      p.pierce_constant_mm2_s = published->value;
    } else if (vp) {
      p.pierce_constant_mm2_s = vp->value * s.spot_diameter_mm;
    } else if (stem && tp) {
      p.pierce_constant_mm2_s = stem->value / tp->value * s.spot_diameter_mm;
    } else {
      continue;
    }
    p.spot_diameter_mm = s.spot_diameter_mm;
    p.n = s.n;
    if (const auto sd = s.sd[Index(Quantity::kPierceConstant)]) {
      p.sigma = *sd / std::sqrt(static_cast<double>(s.n));
      ++with_sd;
    }
    p.label = s.where.ToString();
    p.session = index_of(s.session, s.spot_diameter_mm, &p.setting);
    rows.push_back(p);
    ++summaries;
  }
  if (trials > 0 && summaries > 0) {
    throw InputError(
        "the tables hold both per-trial rows and summary rows of pierce experiments; fit one "
        "kind at a time (per-trial data are preferred)");
  }
  if (trials == 0 && summaries == 0) {
    throw InputError(
        "no pierce trials to fit: expected rows of experiment spot_coarse or spot_fine with a "
        "pierce time (or a published C_p)");
  }
  if (summaries > 0) {
    data.kind = DataKind::kSummaries;
    data.points = std::move(rows);
    if (with_sd == summaries) {
      data.weighting = "1/sigma, sigma = sd/sqrt(n)";
      data.sigma_known = true;
    } else {
      if (with_sd > 0) {
        data.warnings.push_back(
            "only some summary rows give pierce_constant_mm2_s_sd; ignoring sd and weighting by "
            "sqrt(n)");
      }
      for (auto& p : data.points) p.sigma.reset();
      bool equal_n = true;
      for (const auto& p : data.points) equal_n &= (p.n == data.points.front().n);
      data.weighting = equal_n ? "none" : "relative sqrt(n)";
    }
  }
  return data;
}

namespace {

// 1.4826 · MAD: the standard deviation of normal data, robust to outliers.
// Floored at kMinSpreadLog: repeated trials never agree better than the
// stems and the timing allow (a frame is 3% of a 1 s pierce at 30 fps), and
// near-identical values must not make every small difference many
// deviations away.
constexpr double kMinSpreadLog = 0.03;
double RobustSd(const std::vector<double>& v) {
  return std::max(1.4826 * Mad(v), kMinSpreadLog);
}

}  // namespace

// Each trial against the median of the other trials of its setting (leave
// one out, so an outlier does not pull its own reference), in ln C_p, where
// multiplicative timing noise has the same spread at every level. One robust
// spread for all settings: a setting of 3 or 4 trials cannot estimate its
// own.
std::vector<DataFlag> CheckCpData(const CpData& data) {
  std::vector<DataFlag> flags;
  if (data.kind != DataKind::kTrials) return flags;
  constexpr size_t kMinOthers = 2, kMinPooled = 10;
  std::map<int, std::vector<size_t>> by_setting;
  for (size_t i = 0; i < data.points.size(); ++i) by_setting[data.points[i].setting].push_back(i);
  std::vector<std::optional<double>> reference(data.points.size());
  std::vector<double> pooled;
  for (const auto& [setting, members] : by_setting) {
    if (members.size() < kMinOthers + 1) continue;
    for (size_t i : members) {
      std::vector<double> others;
      for (size_t j : members) {
        if (j != i) others.push_back(std::log(data.points[j].pierce_constant_mm2_s));
      }
      reference[i] = Median(others);
      pooled.push_back(std::log(data.points[i].pierce_constant_mm2_s) - *reference[i]);
    }
  }
  if (pooled.size() < kMinPooled) return flags;
  const double sd = RobustSd(pooled);
  const double limit = InfoOf(DataCheck::kTrialOutlier).threshold;
  for (size_t i = 0; i < data.points.size(); ++i) {
    if (!reference[i]) continue;
    const CpPoint& p = data.points[i];
    const double z = (std::log(p.pierce_constant_mm2_s) - *reference[i]) / sd;
    if (std::abs(z) <= limit) continue;
    flags.push_back({DataCheck::kTrialOutlier, p.label,
                     fmt::format("C_p {:.4g} mm^2/s at spot {:g} mm ({}) is {:.3g} times the median of "
                                 "the other trials of its setting ({:.4g}), {:+.2g} robust sd",
                                 p.pierce_constant_mm2_s, p.spot_diameter_mm, data.sessions[p.session],
                                 p.pierce_constant_mm2_s / std::exp(*reference[i]), std::exp(*reference[i]),
                                 z)});
  }
  return flags;
}

}  // namespace stemcut::optimum
