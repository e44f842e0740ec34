// Every bad-input case of the trial tables, end to end through the CLI: a
// one-line message naming file, line and column, exit code 2, and an output
// file that is left exactly as it was.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "stemcut/cli/cli.h"
#include "test_util.h"

namespace stemcut::cli {
namespace {

struct BadInputCase {
  const char* name;
  const char* table;     // file content
  const char* expected;  // message after "stemcut tabulate: error: <file>"
};

constexpr char kHeader[] = "trial_id,experiment,spot_diameter_mm,stem_diameter_mm,pierce_time_s\n";

std::string WithHeader(const char* rows) {
  return std::string(kHeader) + rows;
}

// Test names carry the case name; this keeps CTest's listing readable.
void PrintTo(const BadInputCase& c, std::ostream* os) {
  *os << c.name;
}

class BadInput : public ::testing::TestWithParam<BadInputCase> {};

TEST_P(BadInput, OneLineExitTwoNothingWritten) {
  const BadInputCase& c = GetParam();
  const auto dir = stemcut::testing::ScratchDir(std::string("bad_input_") + c.name);
  const std::string table = stemcut::testing::WriteText(dir / "trials.csv", c.table);
  const auto output = dir / "out.csv";
  stemcut::testing::WriteText(output, "previous result\n");

  std::ostringstream out, err;
  Context ctx{out, err};
  const int code = cli::Run({"tabulate", table, "--output", output.string()}, ctx);

  EXPECT_EQ(code, kExitBadInput);
  EXPECT_EQ(err.str(), "stemcut tabulate: error: " + table + c.expected + "\n");
  EXPECT_EQ(out.str(), "");
  EXPECT_EQ(stemcut::testing::ReadText(output), "previous result\n");
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 2) << "a temporary file was left behind";
}

const std::string kMissingColumn =
    "trial_id,experiment,spot_diameter_mm,pierce_time_s\nt1,spot_fine,0.5,1.0\n";
const std::string kUnknownExperiment = WithHeader("t1,spot_medium,0.5,2.2,1.0\n");
const std::string kNonNumeric = WithHeader("t1,spot_fine,0.5,2.2,1.0\nt2,spot_fine,0.5,2,2mm\n");
const std::string kNan = WithHeader("t1,spot_fine,nan,2.2,1.0\n");
const std::string kInf = WithHeader("t1,spot_fine,0.5,2.2,Inf\n");
const std::string kZeroDiameter = WithHeader("t1,spot_fine,0.5,0,1.0\n");
const std::string kNegativeTime = WithHeader("t1,spot_fine,0.5,2.2,-0.3\n");
const std::string kDuplicate = WithHeader("t1,spot_fine,0.5,2.2,1.0\nt1,spot_fine,0.6,2.2,1.1\n");
const std::string kSemicolon =
    "trial_id;experiment;spot_diameter_mm;stem_diameter_mm;pierce_time_s\nt1;spot_fine;0.5;2.2;1\n";
const std::string kRagged = WithHeader("t1,spot_fine,0.5,2.2\n");

INSTANTIATE_TEST_SUITE_P(
    Tables, BadInput,
    ::testing::Values(
        BadInputCase{"missing_column", kMissingColumn.c_str(),
                     ":1: missing column 'stem_diameter_mm' (stem diameter in mm)"},
        BadInputCase{"unknown_experiment", kUnknownExperiment.c_str(),
                     ":2:2 (experiment): unknown experiment 'spot_medium'; expected one of "
                     "lateral_speed, spot_coarse, spot_fine, harvest"},
        BadInputCase{
            "non_numeric", kNonNumeric.c_str(),
            ":3:5 (pierce_time_s): expected a positive number (pierce time, s), got '2mm'"},
        BadInputCase{"nan", kNan.c_str(),
                     ":2:3 (spot_diameter_mm): expected a positive number (spot diameter, mm), got "
                     "'nan' (NaN/Inf not allowed)"},
        BadInputCase{"inf", kInf.c_str(),
                     ":2:5 (pierce_time_s): expected a positive number (pierce time, s), got 'Inf' "
                     "(NaN/Inf not allowed)"},
        BadInputCase{
            "zero_diameter", kZeroDiameter.c_str(),
            ":2:4 (stem_diameter_mm): expected a positive number (stem diameter, mm), got '0'"},
        BadInputCase{
            "negative_time", kNegativeTime.c_str(),
            ":2:5 (pierce_time_s): expected a positive number (pierce time, s), got '-0.3'"},
        BadInputCase{"empty_file", "", ": empty table: expected a header line and data rows"},
        BadInputCase{"header_only", kHeader, ":1: table has a header but no data rows"},
        BadInputCase{"wrong_delimiter", kSemicolon.c_str(),
                     ":1: header is separated by ';'; expected comma-separated columns"},
        BadInputCase{"ragged_row", kRagged.c_str(),
                     ":2: expected 5 comma-separated fields as in the header, found 4"}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

// The duplicate's message names both rows, so it is checked on its own.
TEST(BadInputDuplicate, NamesBothRows) {
  const auto dir = stemcut::testing::ScratchDir("bad_input_duplicate_both");
  const std::string table = stemcut::testing::WriteText(dir / "trials.csv", kDuplicate);
  std::ostringstream out, err;
  Context ctx{out, err};
  EXPECT_EQ(cli::Run({"tabulate", table}, ctx), kExitBadInput);
  EXPECT_EQ(err.str(), "stemcut tabulate: error: " + table +
                           ":3:1 (trial_id): duplicate trial_id 't1' (first at " + table + ":2)\n");
  EXPECT_EQ(out.str(), "");
}

}  // namespace
}  // namespace stemcut::cli
