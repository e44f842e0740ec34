// Results as tables in the data vocabulary (CSV/JSON) and paper-style Markdown.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "stemcut/analysis/lateral.h"
#include "stemcut/analysis/tabulate.h"
#include "stemcut/core/output_table.h"

namespace stemcut {

// One row per setting: keys, n, then for each quantity its mean, _sd,
// _ci95_lo, _ci95_hi and, for published rows, the _recomputed columns.
OutputTable TabulateTable(const TabulateResult& result);
// One row per trial with its derived quantities.
OutputTable PerTrialTable(const TabulateResult& result);
// Tables laid out like the paper's (one per experiment and session), with a
// check column and a note for every published value that disagrees.
// TabulateTable's rows (level "setting") and then one row per trial (level
// "trial": its quantities in the means' columns, n 1, the statistics empty),
// under one header: `tabulate --per-trial`'s CSV. Read back, its trials are
// read and its setting rows skipped.
OutputTable SummaryAndTrialsTable(const TabulateResult& result);

// Per setting, one section per experiment and session; with `per_trial`, a
// "Trials" table after them (every trial with its derived quantities,
// columns no trial fills left out).
std::string TabulateMarkdown(const TabulateResult& result, bool per_trial = false);
// {"schema": "stemcut.tabulate/1", "rows": [...], "flags": [...]} (+ "trials").
nlohmann::json TabulateJson(const TabulateResult& result, bool per_trial);

OutputTable LateralTable(const LateralResult& result);
std::string LateralMarkdown(const LateralResult& result);
nlohmann::json LateralJson(const LateralResult& result);

}  // namespace stemcut
