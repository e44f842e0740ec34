#include "stemcut/analysis/render.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "stemcut/core/number.h"

namespace stemcut {
namespace {

Cell Opt(const std::optional<double>& v) {
  return OptionalCell(v);
}

std::string Name(Quantity q, std::string_view suffix_text = {}) {
  return std::string(ColumnName(q)) + std::string(suffix_text);
}

// A published number with the digits it was printed with ("2.00", "32.0").
std::string FormatWritten(const WrittenNumber& n) {
  const int decimals = static_cast<int>(std::lround(-std::log10(2.0 * n.half_unit)));
  return decimals >= 0 ? FormatFixed(n.value, decimals) : FormatShortest(n.value);
}

// "1.72" for a published value; "1.72 ± 0.31 [1.50, 1.94]" for a sample.
std::string MdCell(const TabulateRow& row, Quantity q, const TabulateResult& result) {
  const auto& s = row.stats[Index(q)];
  if (!s) {
    const auto v = result.Value(row, q);
    return v ? FormatSignificant(*v, 3) + " (recomputed)" : "";
  }
  if (row.published && !s->sd) return FormatWritten(*row.published_mean[Index(q)]);
  std::string out = FormatSignificant(s->mean, 3);
  if (s->sd) out += " ± " + FormatSignificant(*s->sd, 2);
  if (s->ci95_lo) {
    out +=
        " [" + FormatSignificant(*s->ci95_lo, 3) + ", " + FormatSignificant(*s->ci95_hi, 3) + "]";
  }
  return out;
}

std::string MdCheck(const TabulateRow& row) {
  if (!row.published) return "";
  std::string out;
  for (Quantity q : kAllQuantities) {
    const auto& r = row.recomputed[Index(q)];
    if (!r || !r->agrees || *r->agrees) continue;
    if (!out.empty()) out += "; ";
    out += fmt::format("{} recomputed {:.3g} [{:.3g}, {:.3g}] disagrees", ColumnName(q), r->value,
                       r->lo, r->hi);
  }
  return out.empty() ? "agrees" : out;
}

}  // namespace

OutputTable TabulateTable(const TabulateResult& result) {
  OutputTable table;
  table.columns = {std::string(col::kSession),
                   std::string(col::kExperiment),
                   std::string(col::kSpotDiameter),
                   std::string(col::kLateralSpeed),
                   std::string(col::kN),
                   std::string(col::kSource)};
  for (Quantity q : kAllQuantities) {
    for (std::string_view s : {std::string_view(), suffix::kSd, suffix::kCi95Lo, suffix::kCi95Hi}) {
      table.columns.push_back(Name(q, s));
    }
  }
  // The check of published rows against their own means: columns only when
  // a published summary row is there to fill them.
  const bool any_published = std::any_of(result.rows.begin(), result.rows.end(),
                                         [](const TabulateRow& row) { return row.published; });
  for (Quantity q : kAllQuantities) {
    if (!IsDerived(q) || !any_published) continue;
    for (std::string_view s :
         {suffix::kRecomputed, suffix::kRecomputedLo, suffix::kRecomputedHi, suffix::kAgrees}) {
      table.columns.push_back(Name(q, s));
    }
  }
  table.columns.push_back(std::string(col::kNotes));

  for (const TabulateRow& row : result.rows) {
    std::vector<Cell> cells = {row.session,
                               std::string(ToString(row.experiment)),
                               row.spot_diameter_mm,
                               Opt(row.lateral_speed_mm_s),
                               static_cast<long long>(row.n),
                               std::string(row.published ? "published" : "trials")};
    for (Quantity q : kAllQuantities) {
      const auto& s = row.stats[Index(q)];
      cells.push_back(s ? Cell(s->mean) : Cell());
      cells.push_back(s ? Opt(s->sd) : Cell());
      cells.push_back(s ? Opt(s->ci95_lo) : Cell());
      cells.push_back(s ? Opt(s->ci95_hi) : Cell());
    }
    for (Quantity q : kAllQuantities) {
      if (!IsDerived(q) || !any_published) continue;
      const auto& r = row.recomputed[Index(q)];
      cells.push_back(r ? Cell(r->value) : Cell());
      cells.push_back(r ? Cell(r->lo) : Cell());
      cells.push_back(r ? Cell(r->hi) : Cell());
      cells.push_back(r && r->agrees ? Cell(*r->agrees) : Cell());
    }
    cells.push_back(row.notes);
    table.AddRow(std::move(cells));
  }
  return table;
}

OutputTable PerTrialTable(const TabulateResult& result) {
  OutputTable table;
  table.columns = {std::string(col::kTrialId), std::string(col::kSession),
                   std::string(col::kExperiment), std::string(col::kSpotDiameter),
                   std::string(col::kLateralSpeed)};
  for (Quantity q : kAllQuantities) table.columns.push_back(Name(q));
  table.columns.push_back(std::string(col::kVideo));
  table.columns.push_back(std::string(col::kNotes));
  for (const PerTrialRow& row : result.per_trial) {
    const Trial& t = *row.trial;
    std::vector<Cell> cells = {t.trial_id, t.session, std::string(ToString(t.experiment)),
                               t.spot_diameter_mm, Opt(t.lateral_speed_mm_s)};
    for (Quantity q : kAllQuantities) cells.push_back(Opt(row.quantities[Index(q)]));
    cells.push_back(t.video);
    cells.push_back(t.notes);
    table.AddRow(std::move(cells));
  }
  return table;
}

OutputTable SummaryAndTrialsTable(const TabulateResult& result) {
  const OutputTable summary = TabulateTable(result);
  OutputTable table;
  table.columns = {std::string(col::kLevel), std::string(col::kTrialId)};
  table.columns.insert(table.columns.end(), summary.columns.begin(),
                       summary.columns.end() - 1);  // notes last
  table.columns.push_back(std::string(col::kVideo));
  table.columns.push_back(std::string(col::kNotes));
  for (const auto& row : summary.rows) {
    std::vector<Cell> cells = {std::string(col::kLevelSetting), Cell()};
    cells.insert(cells.end(), row.begin(), row.end() - 1);
    cells.push_back(Cell());
    cells.push_back(row.back());
    table.rows.push_back(std::move(cells));
  }
  // Trial rows: PerTrialTable's cells under their own columns (each quantity
  // in its mean's), n 1, the summary-only cells empty.
  auto column = [&](std::string_view name) {
    const auto at = std::find(table.columns.begin(), table.columns.end(), name);
    if (at == table.columns.end())
      throw std::logic_error("SummaryAndTrialsTable: no column " + std::string(name));
    return static_cast<size_t>(at - table.columns.begin());
  };
  const OutputTable trials = PerTrialTable(result);
  for (const auto& row : trials.rows) {
    std::vector<Cell> cells(table.columns.size());
    for (size_t c = 0; c < trials.columns.size(); ++c) cells[column(trials.columns[c])] = row[c];
    cells[column(col::kLevel)] = std::string(col::kLevelTrial);
    cells[column(col::kN)] = 1LL;
    cells[column(col::kSource)] = std::string(col::kLevelTrial);
    table.rows.push_back(std::move(cells));
  }
  return table;
}

std::string TabulateMarkdown(const TabulateResult& result, bool per_trial) {
  std::string out;
  // Sections in order of first appearance of (experiment, session).
  std::vector<std::pair<Experiment, std::string>> sections;
  for (const TabulateRow& row : result.rows) {
    const std::pair<Experiment, std::string> key{row.experiment, row.session};
    if (std::find(sections.begin(), sections.end(), key) == sections.end()) sections.push_back(key);
  }
  for (const auto& [experiment, session] : sections) {
    const bool pierce = MeasuresPierce(experiment);
    bool any_published = false;
    bool any_speed = false;
    for (const TabulateRow& row : result.rows) {
      if (row.experiment != experiment || row.session != session) continue;
      any_published |= row.published;
      any_speed |= row.lateral_speed_mm_s.has_value();
    }
    OutputTable table;
    table.columns = {std::string(col::kSpotDiameter)};
    if (any_speed) table.columns.push_back(std::string(col::kLateralSpeed));
    table.columns.push_back(std::string(col::kN));
    std::vector<Quantity> shown = {Quantity::kStemDiameter};
    if (pierce) {
      shown.insert(shown.end(),
                   {Quantity::kPierceTime, Quantity::kPierceVelocity, Quantity::kPierceConstant});
    } else {
      shown.insert(shown.end(), {Quantity::kCutTime, Quantity::kCutVelocity});
    }
    for (Quantity q : shown) table.columns.push_back(Name(q));
    if (any_published) table.columns.push_back("check");
    for (const TabulateRow& row : result.rows) {
      if (row.experiment != experiment || row.session != session) continue;
      std::vector<Cell> cells = {FormatShortest(row.spot_diameter_mm)};
      if (any_speed) {
        cells.push_back(row.lateral_speed_mm_s ? FormatShortest(*row.lateral_speed_mm_s) : "");
      }
      cells.push_back(static_cast<long long>(row.n));
      for (Quantity q : shown) cells.push_back(MdCell(row, q, result));
      if (any_published) cells.push_back(MdCheck(row));
      table.AddRow(std::move(cells));
    }
    out += fmt::format("### {} — session {}{}\n\n", ToString(experiment), session,
                       any_published ? " (published means)" : " (mean ± sd [95% CI])");
    out += ToMarkdown(table);
    out += '\n';
  }
  if (!result.flags.empty()) {
    out += "Published values that disagree with their recomputation from the published means:\n\n";
    for (const std::string& flag : result.flags) out += "- " + flag + "\n";
    out +=
        "\nA mean of per-trial products (how C_p and v_p are usually averaged) need not equal the "
        "product of the means, so a disagreement flags the table, not the data.\n";
  }
  if (per_trial && !result.per_trial.empty()) {
    if (!result.flags.empty()) out += '\n';
    out += "### Trials\n\n" + ToMarkdown(WithoutEmptyColumns(PerTrialTable(result)));
  }
  return out;
}

nlohmann::json TabulateJson(const TabulateResult& result, bool per_trial) {
  nlohmann::json j;
  j["schema"] = "stemcut.tabulate/1";
  j["rows"] = ToJsonRows(TabulateTable(result));
  if (per_trial) j["trials"] = ToJsonRows(PerTrialTable(result));
  j["flags"] = result.flags;
  return j;
}

OutputTable LateralTable(const LateralResult& result) {
  OutputTable table;
  table.columns = {std::string(col::kSession),
                   std::string(col::kSpotDiameter),
                   "data",
                   "n_points",
                   "n_speeds",
                   "lateral_speed_min_mm_s",
                   "lateral_speed_max_mm_s",
                   std::string(col::kCutVelocity),
                   "slope",
                   "slope_ci95_lo",
                   "slope_ci95_hi",
                   "slope_p_value",
                   "r_squared",
                   "anova_f",
                   "anova_df_between",
                   "anova_df_within",
                   "anova_p_value",
                   "verdict"};
  for (const LateralGroup& g : result.groups) {
    const auto& r = g.regression;
    const auto& a = g.anova;
    table.AddRow({g.session, g.spot_diameter_mm, std::string(g.per_trial ? "trials" : "means"),
                  static_cast<long long>(g.n_points), static_cast<long long>(g.n_speeds),
                  g.lateral_speed_min_mm_s, g.lateral_speed_max_mm_s, g.cut_velocity_mean_mm_s,
                  r.valid ? Cell(r.slope) : Cell(), r.valid ? Cell(r.slope_ci95_lo) : Cell(),
                  r.valid ? Cell(r.slope_ci95_hi) : Cell(), r.valid ? Cell(r.p_value) : Cell(),
                  r.valid ? Cell(r.r_squared) : Cell(), a.valid ? Cell(a.f) : Cell(),
                  a.valid ? Cell(a.df_between) : Cell(), a.valid ? Cell(a.df_within) : Cell(),
                  a.valid ? Cell(a.p_value) : Cell(), g.verdict});
  }
  return table;
}

std::string LateralMarkdown(const LateralResult& result) {
  OutputTable table = LateralTable(result);
  table.columns.pop_back();  // the verdicts follow the table as sentences
  for (auto& row : table.rows) row.pop_back();
  std::string out = "### Lateral laser speed vs cut velocity\n\n" + ToMarkdown(table, 3) + "\n";
  size_t start = 0;
  while (start < result.verdict.size()) {
    const size_t end = std::min(result.verdict.find('\n', start), result.verdict.size());
    out += "- " + result.verdict.substr(start, end - start) + "\n";
    start = end + 1;
  }
  return out;
}

nlohmann::json LateralJson(const LateralResult& result) {
  nlohmann::json j;
  j["schema"] = "stemcut.lateral/1";
  j["alpha"] = result.alpha;
  j["groups"] = ToJsonRows(LateralTable(result));
  j["verdict"] = result.verdict;
  return j;
}

}  // namespace stemcut
