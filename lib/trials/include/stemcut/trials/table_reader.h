// Reading and validating trial tables.
//
// A table whose header has an `n` column is a summary table (one row per
// setting: published means over n trials); any other table is a per-trial
// table (one row per trial). A table with both `n` and `trial_id` may mix
// them: a row with a trial_id is a trial (n empty or 1), one without is a
// summary row. Both use the column names of the data vocabulary
// (data/README.md). Every problem is an InputError naming file, line, column
// and what was expected.
#pragma once

#include <string>
#include <vector>

#include "stemcut/core/csv.h"
#include "stemcut/trials/trial.h"

namespace stemcut {

struct ReadReport {
  std::vector<std::string> warnings;  // e.g. columns stemcut does not know, which it ignores
};

// Validates one parsed table and appends its rows to *set. Checks trial_id
// uniqueness against rows already in *set.
void AppendTable(const CsvTable& table, TrialSet* set, ReadReport* report);

// Reads every file in order into one TrialSet.
TrialSet ReadTrialTables(const std::vector<std::string>& paths, ReadReport* report);

}  // namespace stemcut
