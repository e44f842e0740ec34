#include "stemcut/analysis/tabulate.h"

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <map>
#include <tuple>

#include "stemcut/core/number.h"

namespace stemcut {
namespace {

// Ratio num / den over the rounding intervals of both, optionally scaled by an exact factor.
RecomputedValue RatioOfWritten(const WrittenNumber& num, const WrittenNumber& den, double factor) {
  RecomputedValue r;
  r.value = factor * num.value / den.value;
  const double den_lo = den.value - den.half_unit;
  r.lo = factor * (num.value - num.half_unit) / (den.value + den.half_unit);
  r.hi = den_lo > 0.0 ? factor * (num.value + num.half_unit) / den_lo : kInfinity;
  return r;
}

void Recompute(const SummaryRow& s, TabulateRow* row, std::vector<std::string>* flags) {
  const auto& stem = s.mean[Index(Quantity::kStemDiameter)];
  const auto& tp = s.mean[Index(Quantity::kPierceTime)];
  const auto& tc = s.mean[Index(Quantity::kCutTime)];
  auto set = [&](Quantity q, RecomputedValue r) {
    const auto& published = s.mean[Index(q)];
    if (published) {
      const double lo = published->value - published->half_unit;
      const double hi = published->value + published->half_unit;
      r.agrees = !(hi < r.lo || lo > r.hi);
      if (!*r.agrees) {
        flags->push_back(
            fmt::format("{}: published {} = {} is outside [{:.4g}, {:.4g}], the range of {:.4g} "
                        "recomputed from the published means and their rounding",
                        s.where.ToString(), ColumnName(q), published->value, r.lo, r.hi, r.value));
      }
    }
    row->recomputed[Index(q)] = r;
  };
  if (stem && tp) {
    set(Quantity::kPierceVelocity, RatioOfWritten(*stem, *tp, 1.0));
    set(Quantity::kPierceConstant, RatioOfWritten(*stem, *tp, s.spot_diameter_mm));
  }
  if (stem && tc) set(Quantity::kCutVelocity, RatioOfWritten(*stem, *tc, 1.0));
}

}  // namespace

std::optional<double> TabulateResult::Value(const TabulateRow& row, Quantity q) const {
  if (row.stats[Index(q)]) return row.stats[Index(q)]->mean;
  if (row.recomputed[Index(q)]) return row.recomputed[Index(q)]->value;
  return std::nullopt;
}

TabulateResult Tabulate(const TrialSet& set) {
  TabulateResult result;

  // Per-trial groups, in order of first appearance.
  using Key = std::tuple<int, std::string, double, double>;
  std::map<Key, size_t> group_of;
  std::vector<std::vector<size_t>> groups;  // indices into result.per_trial
  for (const Trial& t : set.trials) {
    const Key key{static_cast<int>(t.experiment), t.session, t.spot_diameter_mm,
                  t.lateral_speed_mm_s.value_or(-1.0)};
    auto [it, inserted] = group_of.emplace(key, groups.size());
    if (inserted) groups.emplace_back();
    groups[it->second].push_back(result.per_trial.size());
    result.per_trial.push_back({&t, QuantitiesOf(t)});
  }
  for (const auto& members : groups) {
    const Trial& first = *result.per_trial[members.front()].trial;
    TabulateRow row;
    row.session = first.session;
    row.experiment = first.experiment;
    row.spot_diameter_mm = first.spot_diameter_mm;
    row.lateral_speed_mm_s = first.lateral_speed_mm_s;
    row.n = static_cast<int>(members.size());
    row.where = first.where;
    for (Quantity q : kAllQuantities) {
      std::vector<double> values;
      for (size_t m : members) {
        if (const auto& v = result.per_trial[m].quantities[Index(q)]) values.push_back(*v);
      }
      if (!values.empty()) row.stats[Index(q)] = stats::Summarize(values);
    }
    result.rows.push_back(std::move(row));
  }

  for (const SummaryRow& s : set.summaries) {
    TabulateRow row;
    row.session = s.session;
    row.experiment = s.experiment;
    row.spot_diameter_mm = s.spot_diameter_mm;
    row.lateral_speed_mm_s = s.lateral_speed_mm_s;
    row.n = s.n;
    row.published = true;
    row.notes = s.notes;
    row.where = s.where;
    for (Quantity q : kAllQuantities) {
      if (const auto& mean = s.mean[Index(q)]) {
        row.published_mean[Index(q)] = *mean;
        row.stats[Index(q)] = stats::SummaryFromMoments(s.n, mean->value, s.sd[Index(q)]);
      }
    }
    Recompute(s, &row, &result.flags);
    result.rows.push_back(std::move(row));
  }
  return result;
}

}  // namespace stemcut
