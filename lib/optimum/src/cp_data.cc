#include "stemcut/optimum/cp_data.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "stemcut/core/error.h"
#include "stemcut/stats/order.h"

namespace stemcut::optimum {

using stats::Mad;
using stats::Median;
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
        "the tables hold both per-trial rows and summary rows of pierce experiments; fit one kind "
        "at a time (per-trial data are preferred)");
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

// C_p normalises the pierce time by the stem and the spot, so a trial whose
// C_p is a factor of ten from the study's median is not a pierce of that stem
// at that spot, whatever the curve: the paper's whole spot range spans a
// factor of 7 in C_p.
void ImplausibleDurations(const CpData& data, std::vector<DataFlag>* flags) {
  constexpr size_t kMinTrials = 5;
  if (data.points.size() < kMinTrials) return;
  std::vector<double> logs;
  for (const CpPoint& p : data.points) logs.push_back(std::log(p.pierce_constant_mm2_s));
  const double median = Median(logs);
  const double factor = InfoOf(DataCheck::kImplausibleDuration).threshold;
  for (size_t i = 0; i < data.points.size(); ++i) {
    const CpPoint& p = data.points[i];
    const double ratio = std::exp(logs[i] - median);
    if (ratio <= factor && ratio >= 1.0 / factor) continue;
    flags->push_back(
        {DataCheck::kImplausibleDuration, p.label,
         fmt::format("C_p {:.4g} mm^2/s at spot {:g} mm ({}) is {:.3g} times the median of the "
                     "study's {} trials ({:.4g})",
                     p.pierce_constant_mm2_s, p.spot_diameter_mm, data.sessions[p.session], ratio,
                     data.points.size(), std::exp(median))});
  }
}

// Settings across sessions. Sessions differ in level (stems stored and
// warmed differently), so each setting's median ln C_p m[s][d] is split by
// median polish into a session level a[s], a spot effect b[d] and a residual
// e[s][d] = m - a - b. A residual far beyond what the trials' scatter and
// the other residuals allow marks a whole setting that departs from the
// shape the other sessions show at that spot: a wrong capture rate, a lens
// moved, a stem batch swapped. With two sessions the residuals come in
// opposite pairs and both settings of the pair are flagged: the data cannot
// say which one is off.
void SettingOutliers(const CpData& data, double trial_sd, std::vector<DataFlag>* flags) {
  constexpr int kMinSharedSpots = 3;
  constexpr size_t kMinResidualsForMad = 10;
  struct Setting {
    int session;
    double spot_mm;
    double median_log;
    int n;
  };
  std::map<int, std::vector<double>> logs;
  std::map<int, const CpPoint*> first;
  for (const CpPoint& p : data.points) {
    logs[p.setting].push_back(std::log(p.pierce_constant_mm2_s));
    first.emplace(p.setting, &p);
  }
  std::map<double, std::set<int>> sessions_at;  // spot -> sessions that tested it
  for (const auto& [setting, p] : first) sessions_at[p->spot_diameter_mm].insert(p->session);
  std::vector<Setting> cells;
  for (const auto& [setting, p] : first) {
    if (sessions_at[p->spot_diameter_mm].size() < 2) continue;
    cells.push_back({p->session, p->spot_diameter_mm, Median(logs[setting]),
                     static_cast<int>(logs[setting].size())});
  }
  std::map<int, int> shared_spots;
  for (const Setting& c : cells) ++shared_spots[c.session];
  std::erase_if(cells, [&](const Setting& c) { return shared_spots[c.session] < kMinSharedSpots; });
  std::set<int> sessions;
  std::set<double> spots;
  for (const Setting& c : cells) sessions.insert(c.session), spots.insert(c.spot_mm);
  if (sessions.size() < 2) return;
  std::map<int, double> level;
  std::map<double, double> effect;
  for (int iteration = 0; iteration < 20; ++iteration) {
    for (int s : sessions) {
      std::vector<double> v;
      for (const Setting& c : cells) {
        if (c.session == s) v.push_back(c.median_log - effect[c.spot_mm]);
      }
      level[s] = Median(v);
    }
    for (double d : spots) {
      std::vector<double> v;
      for (const Setting& c : cells) {
        if (c.spot_mm == d) v.push_back(c.median_log - level[c.session]);
      }
      effect[d] = Median(v);
    }
  }
  std::vector<double> residuals;
  for (const Setting& c : cells)
    residuals.push_back(c.median_log - level[c.session] - effect[c.spot_mm]);
  const double mad_sd = residuals.size() >= kMinResidualsForMad ? 1.4826 * Mad(residuals) : 0.0;
  // A two-way additive fit leaves residuals of variance
  // sigma_m^2 (S-1)(D-1)/(S D), sigma_m that of a setting's median
  // (1.2533 sigma / sqrt(n) for large n, the mean's below 3 trials).
  const double s_count = static_cast<double>(sessions.size()),
               d_count = static_cast<double>(spots.size());
  const double shrink = std::sqrt((s_count - 1.0) * (d_count - 1.0) / (s_count * d_count));
  const double limit = InfoOf(DataCheck::kSettingOutlier).threshold;
  for (size_t i = 0; i < cells.size(); ++i) {
    const Setting& c = cells[i];
    const double median_factor = c.n >= 3 ? 1.2533 : 1.0;
    const double noise_sd = median_factor * trial_sd / std::sqrt(static_cast<double>(c.n)) * shrink;
    const double sd = std::max(mad_sd, noise_sd);
    const double z = residuals[i] / sd;
    if (std::abs(z) <= limit) continue;
    flags->push_back(
        {DataCheck::kSettingOutlier,
         fmt::format("{} at {:g} mm", data.sessions[c.session], c.spot_mm),
         fmt::format("its median C_p {:.4g} mm^2/s ({} trials) is {:.3g} times what the other "
                     "sessions at {:g} mm predict for this session's level, {:+.2g} robust sd",
                     std::exp(c.median_log), c.n, std::exp(residuals[i]), c.spot_mm, z)});
  }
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
  auto log_cp = [&](size_t i) { return std::log(data.points[i].pierce_constant_mm2_s); };
  // The median of the setting's other trials, leaving out those already
  // flagged; none with fewer than kMinOthers left.
  auto reference = [&](const std::vector<size_t>& members, size_t i,
                       const std::set<size_t>& flagged) -> std::optional<double> {
    std::vector<double> others;
    for (size_t j : members) {
      if (j != i && !flagged.count(j)) others.push_back(log_cp(j));
    }
    if (others.size() < kMinOthers) return std::nullopt;
    return Median(others);
  };
  std::vector<double> pooled;
  for (const auto& [setting, members] : by_setting) {
    for (size_t i : members) {
      if (const auto ref = reference(members, i, {})) pooled.push_back(log_cp(i) - *ref);
    }
  }
  ImplausibleDurations(data, &flags);
  if (pooled.size() < kMinPooled) return flags;
  const double sd = RobustSd(pooled);
  const double limit = InfoOf(DataCheck::kTrialOutlier).threshold;
  // Within a setting, the most extreme trial beyond the limit is flagged and
  // left out of its neighbours' references, then the rest are tested again:
  // with 3 trials the median of "the other two" is their mean, which one
  // wild trial would drag far enough to flag the good ones.
  for (const auto& [setting, members] : by_setting) {
    std::set<size_t> flagged;
    for (;;) {
      std::optional<size_t> worst;
      double worst_z = 0.0, worst_ref = 0.0;
      for (size_t i : members) {
        if (flagged.count(i)) continue;
        const auto ref = reference(members, i, flagged);
        if (!ref) continue;
        const double z = (log_cp(i) - *ref) / sd;
        if (std::abs(z) > limit && std::abs(z) > std::abs(worst_z))
          worst = i, worst_z = z, worst_ref = *ref;
      }
      if (!worst) break;
      flagged.insert(*worst);
      const CpPoint& p = data.points[*worst];
      flags.push_back(
          {DataCheck::kTrialOutlier, p.label,
           fmt::format("C_p {:.4g} mm^2/s at spot {:g} mm ({}) is {:.3g} times the median of the "
                       "other trials of its setting ({:.4g}), {:+.2g} robust sd",
                       p.pierce_constant_mm2_s, p.spot_diameter_mm, data.sessions[p.session],
                       p.pierce_constant_mm2_s / std::exp(worst_ref), std::exp(worst_ref),
                       worst_z)});
    }
  }
  // A trial's own scatter: each pooled difference also carries the noise of
  // the median of the k others it is taken from (variance pi/2k for k >= 3).
  std::vector<double> others_per_setting;
  for (const auto& [setting, members] : by_setting) {
    if (members.size() >= kMinOthers + 1)
      others_per_setting.push_back(static_cast<double>(members.size() - 1));
  }
  const double k = Median(others_per_setting);
  SettingOutliers(data, sd / std::sqrt(1.0 + (k >= 3 ? M_PI / 2.0 : 1.0) / k), &flags);
  return flags;
}

}  // namespace stemcut::optimum
