// A parameter value is checked as written, before it becomes the field's
// type, in every form a set can come in: params.json, params.h, params.bin
// and the harvester YAML. 257 must not become the uint8_t 1 (the other
// focus side), 65541 not the uint16_t 5.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

#include "run_cli.h"
#include "stemcut/cli/cli.h"
#include "stemcut/paramio/param_files.h"
#include "stemcut/params/crc32.h"
#include "stemcut/params/schema.h"
#include "test_util.h"

namespace stemcut::cli {
namespace {

using ::testing::HasSubstr;

using stemcut::testing::CliResult;
using stemcut::testing::RunCli;

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

const std::string kDefaultsJson = paramio::ParamsToJson(params::Defaults());
const std::string kDefaultsHeader = paramio::ParamsToHeader(params::Defaults(), "a test");

struct Case {
  const char* name;
  std::string file_text;
  const char* file_name;
  const char* expected;  // in the one-line message
};

class WrappedValue : public ::testing::TestWithParam<Case> {};

TEST_P(WrappedValue, IsRefusedWithExitTwoNamingTheField) {
  const Case& c = GetParam();
  const auto dir = stemcut::testing::ScratchDir(std::string("params_value_") + c.name);
  const std::string path = stemcut::testing::WriteText(dir / c.file_name, c.file_text);
  const CliResult r = RunCli({"params", "check", path});
  EXPECT_EQ(r.code, kExitBadInput) << r.out;
  EXPECT_THAT(r.err, HasSubstr(path));
  EXPECT_THAT(r.err, HasSubstr(c.expected));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

std::string BlobWithByte(const char* field, uint8_t value) {
  std::vector<uint8_t> blob = paramio::ParamsToBlob(params::Defaults());
  size_t offset = params::kHeaderSize;
  const params::FieldSpec* f = params::FindField(field);
  for (size_t i = 0; &params::Fields()[i] != f; ++i)
    offset += params::FieldSize(params::Fields()[i].type);
  blob[offset] = value;
  blob[offset + 1] = params::FieldSize(f->type) == 2 ? 0xFF : blob[offset + 1];
  const uint32_t crc = params::Crc32(blob.data(), blob.size() - 4);
  for (int i = 0; i < 4; ++i) blob[blob.size() - 4 + i] = static_cast<uint8_t>(crc >> (8 * i));
  return std::string(blob.begin(), blob.end());
}

INSTANTIATE_TEST_SUITE_P(
    Forms, WrappedValue,
    ::testing::Values(
        Case{"json_focus_257", Replace(kDefaultsJson, "\"focus_side\": 1", "\"focus_side\": 257"),
             "p.json", "focus_side = 257 is out of range (expected a whole number in [0, 1])"},
        Case{"json_debounce_65541",
             Replace(kDefaultsJson, "\"beam_debounce_ms\": 5", "\"beam_debounce_ms\": 65541"),
             "p.json",
             "beam_debounce_ms = 65541 is out of range (expected a whole number in [1, 10] ms)"},
        Case{"json_focus_fraction",
             Replace(kDefaultsJson, "\"focus_side\": 1", "\"focus_side\": 0.6"), "p.json",
             "focus_side = 0.6 is not a whole number"},
        Case{"header_focus_257", Replace(kDefaultsHeader, "kFocusSide = 1;", "kFocusSide = 257;"),
             "params.h", "constant kFocusSide: focus_side = 257 is out of range"},
        Case{"header_debounce_65541",
             Replace(kDefaultsHeader, "kBeamDebounceMs = 5;", "kBeamDebounceMs = 65541;"),
             "params.h", "constant kBeamDebounceMs: beam_debounce_ms = 65541 is out of range"},
        Case{"bin_focus_7", BlobWithByte("focus_side", 7), "p.bin",
             "field focus_side = 7 is out of range"},
        Case{"bin_debounce_65535", BlobWithByte("beam_debounce_ms", 0xFF), "p.bin",
             "field beam_debounce_ms = 65535 is out of range"}),
    [](const ::testing::TestParamInfo<Case>& param) { return std::string(param.param.name); });

// The harvester YAML: its keys that become controller parameters are held
// to the controller's schema, with the line.
TEST(WrappedValue, HarvesterYamlIsRefusedWithTheLine) {
  const auto dir = stemcut::testing::ScratchDir("params_value_yaml");
  const std::string shipped =
      stemcut::testing::ReadText(stemcut::testing::SourcePath("data/config/harvester.yaml"));
  const std::string yaml = stemcut::testing::WriteText(
      dir / "harvester.yaml", Replace(shipped, "beam_debounce_ms: 5 ", "beam_debounce_ms: 65541 "));
  const std::string out = (dir / "tuned.json").string();
  stemcut::testing::WriteText(out, "previous\n");
  const CliResult r =
      RunCli({"tune", "--fit", stemcut::testing::SourcePath("fits/paper/joint.json"), "--optics",
              stemcut::testing::SourcePath("data/config/optics.yaml"), "--harvester", yaml, "--cut",
              stemcut::testing::SourcePath("data/paper/table1_lateral_speed.csv"), "--format",
              "json", "-o", out});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_THAT(r.err, HasSubstr(yaml + ":11"));
  EXPECT_THAT(
      r.err,
      HasSubstr(
          "beam_debounce_ms = 65541 is out of range (expected a whole number in [1, 10] ms)"));
  EXPECT_EQ(stemcut::testing::ReadText(out), "previous\n");
}

TEST(WrappedValue, TheExpectedCutTimeRuleIsReportedAsARule) {
  const auto dir = stemcut::testing::ScratchDir("params_value_rule");
  const std::string path = stemcut::testing::WriteText(
      dir / "p.json",
      Replace(kDefaultsJson, "\"expected_cut_time_s\": 2.88", "\"expected_cut_time_s\": 12"));
  const CliResult r = RunCli({"params", "check", path});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_THAT(
      r.err,
      HasSubstr(
          "the rule \"expected_cut_time_s must not exceed laser_on_time_limit_s\" is broken"));
}

}  // namespace
}  // namespace stemcut::cli
