#include "stemcut/trials/table_reader.h"

#include <map>
#include <set>
#include <tuple>

#include "stemcut/core/number.h"

namespace stemcut {
namespace {

// The magnitudes a table's numbers may have (data/README.md).
constexpr double kSmallestValue = 1e-9;
constexpr double kLargestValue = 1e9;

std::string Quoted(std::string_view s) {
  return "'" + std::string(s) + "'";
}

// Reads typed fields of one row with messages that name the cell.
class RowReader {
 public:
  RowReader(const CsvTable& table, const CsvRow& row) : table_(table), row_(row) {}

  const std::string& Text(int column) const { return row_.fields[column]; }
  SourceLocation Where(int column) const { return table_.Where(row_, column); }
  SourceLocation WhereRow() const { return {table_.path, row_.line, 0, ""}; }

  // A finite number > 0 (or ≥ 0 when allow_zero); nullopt for an empty cell
  // when !required.
  std::optional<WrittenNumber> Number(std::optional<int> column, std::string_view what,
                                      bool required, bool allow_zero = false) const {
    if (!column) return std::nullopt;
    const std::string& text = Text(*column);
    const NumberParse parse = ParseNumber(text);
    const std::string expected = std::string(allow_zero ? "a number >= 0" : "a positive number") +
                                 " (" + std::string(what) + ")";
    switch (parse.status) {
      case NumberStatus::kEmpty:
        if (required) throw InputError(Where(*column), "missing value: expected " + expected);
        return std::nullopt;
      case NumberStatus::kNotANumber:
        throw InputError(Where(*column), "expected " + expected + ", got " + Quoted(text));
      case NumberStatus::kNotFinite:
        throw InputError(Where(*column), "expected " + expected + ", got " + Quoted(text) +
                                             " (NaN/Inf not allowed)");
      case NumberStatus::kOk:
        break;
    }
    const double v = parse.number.value;
    if (allow_zero ? v < 0.0 : v <= 0.0) {
      throw InputError(Where(*column), "expected " + expected + ", got " + Quoted(text));
    }
    // Magnitudes no trial has (a cut time of 4e-320 s, a stem of 1e300 mm)
    // would overflow what is derived from them (v = φ / t): refused here.
    if ((v != 0.0 && v < kSmallestValue) || v > kLargestValue) {
      throw InputError(Where(*column),
                       "expected " + expected + " between 1e-9 and 1e9, got " + Quoted(text));
    }
    return parse.number;
  }

  Experiment ExperimentAt(int column) const {
    Experiment e;
    if (!FromString(Text(column), &e)) {
      throw InputError(Where(column), "unknown experiment " + Quoted(Text(column)) +
                                          "; expected one of " + ExperimentNamesList());
    }
    return e;
  }

  std::string TextOr(std::optional<int> column, std::string fallback) const {
    if (!column || Text(*column).empty()) return fallback;
    return Text(*column);
  }

 private:
  const CsvTable& table_;
  const CsvRow& row_;
};

std::optional<double> ValueOf(const std::optional<WrittenNumber>& n) {
  if (!n) return std::nullopt;
  return n->value;
}

std::set<std::string> KnownColumns(bool summary) {
  std::set<std::string> known = {std::string(col::kSession),      std::string(col::kExperiment),
                                 std::string(col::kSpotDiameter), std::string(col::kLateralSpeed),
                                 std::string(col::kNotes),        std::string(col::kLevel)};
  for (Quantity q : kAllQuantities) known.insert(std::string(ColumnName(q)));
  if (summary) {
    known.insert(std::string(col::kN));
    known.insert(std::string(col::kSource));
    for (Quantity q : kAllQuantities) {
      for (std::string_view s : {suffix::kSd, suffix::kCi95Lo, suffix::kCi95Hi}) {
        known.insert(std::string(ColumnName(q)) + std::string(s));
      }
    }
  } else {
    known.insert(std::string(col::kTrialId));
    known.insert(std::string(col::kVideo));
  }
  return known;
}

void WarnUnknownColumns(const CsvTable& table, bool summary, ReadReport* report,
                        bool also_trials = false) {
  std::set<std::string> known = KnownColumns(summary);
  if (also_trials) known.merge(KnownColumns(false));
  for (size_t c = 0; c < table.header.size(); ++c) {
    if (!known.count(table.header[c])) {
      report->warnings.push_back(table.path + ":" + std::to_string(table.header_line) + ":" +
                                 std::to_string(c + 1) + ": ignoring unknown column " +
                                 Quoted(table.header[c]) + " (see data/README.md)");
    }
  }
}

void AppendTrials(const CsvTable& table, TrialSet* set) {
  const int c_id = table.Require(col::kTrialId, "a per-trial table needs one id per trial");
  const int c_exp = table.Require(col::kExperiment, "one of " + ExperimentNamesList());
  const int c_spot = table.Require(col::kSpotDiameter, "laser spot diameter in mm");
  const int c_stem = table.Require(col::kStemDiameter, "stem diameter in mm");
  const auto c_tp = table.Find(col::kPierceTime);
  const auto c_tc = table.Find(col::kCutTime);
  if (!c_tp && !c_tc) {
    table.Require(col::kPierceTime, "a per-trial table needs pierce_time_s or cut_time_s");
  }
  const auto c_session = table.Find(col::kSession);
  const auto c_speed = table.Find(col::kLateralSpeed);
  const auto c_video = table.Find(col::kVideo);
  const auto c_notes = table.Find(col::kNotes);

  std::map<std::string, SourceLocation> ids;
  for (const Trial& t : set->trials) ids.emplace(t.trial_id, t.where);

  for (const CsvRow& row : table.rows) {
    RowReader r(table, row);
    Trial t;
    t.where = r.WhereRow();
    t.trial_id = r.Text(c_id);
    if (t.trial_id.empty()) throw InputError(r.Where(c_id), "missing value: expected a trial id");
    if (auto [it, inserted] = ids.emplace(t.trial_id, t.where); !inserted) {
      throw InputError(r.Where(c_id), "duplicate trial_id " + Quoted(t.trial_id) + " (first at " +
                                          it->second.ToString() + ")");
    }
    t.experiment = r.ExperimentAt(c_exp);
    t.session = r.TextOr(c_session, ToString(t.experiment));
    t.spot_diameter_mm = r.Number(c_spot, "spot diameter, mm", true)->value;
    t.stem_diameter_mm = r.Number(c_stem, "stem diameter, mm", true)->value;
    t.lateral_speed_mm_s = ValueOf(
        r.Number(c_speed, "lateral laser speed, mm/s", t.experiment == Experiment::kLateralSpeed));
    if (t.experiment == Experiment::kLateralSpeed && !c_speed) {
      table.Require(col::kLateralSpeed, "lateral_speed trials need the laser's lateral speed");
    }
    const bool pierce = MeasuresPierce(t.experiment);
    if (pierce && !c_tp) {
      table.Require(col::kPierceTime, std::string(ToString(t.experiment)) + " trials measure it");
    }
    if (!pierce && !c_tc) {
      table.Require(col::kCutTime, std::string(ToString(t.experiment)) + " trials measure it");
    }
    t.pierce_time_s = ValueOf(r.Number(c_tp, "pierce time, s", pierce));
    t.cut_time_s = ValueOf(r.Number(c_tc, "cut time, s", !pierce));
    t.video = r.TextOr(c_video, "");
    t.notes = r.TextOr(c_notes, "");
    set->trials.push_back(std::move(t));
  }
}

void AppendSummaries(const CsvTable& table, TrialSet* set) {
  const int c_exp = table.Require(col::kExperiment, "one of " + ExperimentNamesList());
  const int c_spot = table.Require(col::kSpotDiameter, "laser spot diameter in mm");
  const int c_n = table.Require(col::kN, "trials per row");
  table.Require(col::kStemDiameter, "mean stem diameter in mm");
  const auto c_session = table.Find(col::kSession);
  const auto c_speed = table.Find(col::kLateralSpeed);
  const auto c_notes = table.Find(col::kNotes);
  std::array<std::optional<int>, kQuantityCount> c_mean, c_sd;
  bool any_time = false;
  for (Quantity q : kAllQuantities) {
    c_mean[Index(q)] = table.Find(ColumnName(q));
    c_sd[Index(q)] = table.Find(std::string(ColumnName(q)) + std::string(suffix::kSd));
    if (q != Quantity::kStemDiameter && c_mean[Index(q)]) any_time = true;
  }
  if (!any_time) {
    table.Require(col::kPierceTime, "a summary table needs a time or velocity column");
  }

  using Key = std::tuple<std::string, int, double, double>;
  std::map<Key, SourceLocation> settings;
  for (const SummaryRow& s : set->summaries) {
    settings.emplace(Key{s.session, static_cast<int>(s.experiment), s.spot_diameter_mm,
                         s.lateral_speed_mm_s.value_or(-1.0)},
                     s.where);
  }

  for (const CsvRow& row : table.rows) {
    RowReader r(table, row);
    SummaryRow s;
    s.where = r.WhereRow();
    s.experiment = r.ExperimentAt(c_exp);
    s.session = r.TextOr(c_session, ToString(s.experiment));
    s.spot_diameter_mm = r.Number(c_spot, "spot diameter, mm", true)->value;
    s.lateral_speed_mm_s = ValueOf(
        r.Number(c_speed, "lateral laser speed, mm/s", s.experiment == Experiment::kLateralSpeed));
    const auto n = ParseCount(r.Text(c_n));
    if (!n || *n < 1 || *n > 1000000) {
      throw InputError(r.Where(c_n),
                       "expected a whole number of trials >= 1, got " + Quoted(r.Text(c_n)));
    }
    s.n = static_cast<int>(*n);
    bool any = false;
    for (Quantity q : kAllQuantities) {
      const std::string name(ColumnName(q));
      s.mean[Index(q)] = r.Number(c_mean[Index(q)], "mean " + name, q == Quantity::kStemDiameter);
      if (q != Quantity::kStemDiameter && s.mean[Index(q)]) any = true;
      s.sd[Index(q)] = ValueOf(r.Number(c_sd[Index(q)], "sd of " + name, false, true));
      if (s.sd[Index(q)] && !s.mean[Index(q)]) {
        throw InputError(r.Where(*c_sd[Index(q)]), "sd given without its mean " + Quoted(name));
      }
    }
    if (!any) {
      throw InputError(s.where, "row has no time or velocity: expected at least one of " +
                                    std::string(col::kPierceTime) + ", " +
                                    std::string(col::kCutTime) + " or a velocity");
    }
    const Key key{s.session, static_cast<int>(s.experiment), s.spot_diameter_mm,
                  s.lateral_speed_mm_s.value_or(-1.0)};
    if (auto [it, inserted] = settings.emplace(key, s.where); !inserted) {
      throw InputError(
          s.where,
          "duplicate setting (same session, experiment, spot diameter and lateral speed as " +
              it->second.ToString() + ")");
    }
    s.notes = r.TextOr(c_notes, "");
    set->summaries.push_back(std::move(s));
  }
}

// `tabulate --per-trial`'s CSV (a `level` column): its trial rows, without
// the setting rows derived from them.
CsvTable TrialRowsOf(const CsvTable& read, int level) {
  CsvTable table = read;
  table.rows.clear();
  for (const CsvRow& row : read.rows) {
    const std::string& v = row.fields[level];
    if (v == col::kLevelTrial) {
      table.rows.push_back(row);
    } else if (v != col::kLevelSetting) {
      throw InputError(read.Where(row, level),
                       "expected " + Quoted(std::string(col::kLevelTrial)) + " or " +
                           Quoted(std::string(col::kLevelSetting)) + ", got " + Quoted(v));
    }
  }
  return table;
}

void AppendReadTable(const CsvTable& table, TrialSet* set, ReadReport* report) {
  const auto n_column = table.Find(col::kN);
  const auto id_column = table.Find(col::kTrialId);
  if (n_column && id_column) {
    // A mixed table: rows with a trial_id are trials, rows without are summaries.
    WarnUnknownColumns(table, /*summary=*/true, report, /*also_trials=*/true);
    CsvTable trials = table, summaries = table;
    trials.rows.clear();
    summaries.rows.clear();
    for (const CsvRow& row : table.rows) {
      if (row.fields[*id_column].empty()) {
        summaries.rows.push_back(row);
        continue;
      }
      const std::string& n = row.fields[*n_column];
      if (!n.empty() && n != "1") {
        throw InputError(table.Where(row, *n_column),
                         "a trial row (trial_id set) must leave n empty or 1, got " + Quoted(n));
      }
      trials.rows.push_back(row);
    }
    if (!trials.rows.empty()) AppendTrials(trials, set);
    if (!summaries.rows.empty()) AppendSummaries(summaries, set);
  } else if (n_column) {
    WarnUnknownColumns(table, /*summary=*/true, report);
    AppendSummaries(table, set);
  } else {
    WarnUnknownColumns(table, /*summary=*/false, report);
    AppendTrials(table, set);
  }
  set->files.push_back(table.path);
}

}  // namespace

void AppendTable(const CsvTable& table, TrialSet* set, ReadReport* report) {
  if (const auto level = table.Find(col::kLevel)) {
    AppendReadTable(TrialRowsOf(table, *level), set, report);
  } else {
    AppendReadTable(table, set, report);
  }
}

TrialSet ReadTrialTables(const std::vector<std::string>& paths, ReadReport* report) {
  TrialSet set;
  for (const std::string& path : paths) AppendTable(ReadCsvFile(path), &set, report);
  return set;
}

}  // namespace stemcut
