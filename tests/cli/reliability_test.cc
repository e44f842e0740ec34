// The hostile-user cases that used to crash, pass silently or exit 1: each
// is now one line on stderr naming the file (and where it can, the line and
// key), exit code 2, nothing on stdout, and the output file untouched.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "run_cli.h"
#include "stemcut/cli/cli.h"
#include "test_util.h"

namespace stemcut::cli {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using stemcut::testing::CliResult;
using stemcut::testing::RunCli;

struct Case {
  const char* name;
  std::map<std::string, std::string> files;  // written into the case's directory
  std::vector<std::string> args;  // "@" + name: that file's path; "@" alone: the directory
  const char* expected;           // part of the one-line message
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name;
}

const char kTable[] =
    "trial_id,session,experiment,spot_diameter_mm,stem_diameter_mm,pierce_time_s\n"
    "t1,s,spot_fine,0.5,2.2,1.0\nt2,s,spot_fine,0.7,2.2,1.1\nt3,s,spot_fine,0.9,2.2,1.3\n";

std::string Manifest(const std::string& extra) {
  return "study: s\ntables: [t.csv]\nfits:\n  - {name: f, tables: [t.csv]}\n" + extra +
         "outputs: {fits: out/fits, reports: out/reports}\n";
}

class Reliability : public ::testing::TestWithParam<Case> {};

TEST_P(Reliability, OneLineExitTwoNothingWritten) {
  const Case& c = GetParam();
  const fs::path dir = stemcut::testing::ScratchDir(std::string("reliability_") + c.name);
  for (const auto& [name, content] : c.files) stemcut::testing::WriteText(dir / name, content);
  const fs::path output = dir / "previous.out";
  stemcut::testing::WriteText(output, "previous\n");
  std::vector<std::string> args;
  for (const std::string& a : c.args) {
    if (a == "@") {
      args.push_back(dir.string());
    } else if (a == "@out") {
      args.push_back(output.string());
    } else if (!a.empty() && a[0] == '@') {
      args.push_back((dir / a.substr(1)).string());
    } else {
      args.push_back(a);
    }
  }
  const CliResult o = RunCli(args);
  EXPECT_EQ(o.code, kExitBadInput) << o.err;
  EXPECT_THAT(o.err, HasSubstr(c.expected));
  EXPECT_THAT(o.err, HasSubstr(dir.string())) << "the message names the file";
  EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
  EXPECT_EQ(o.out, "");
  EXPECT_EQ(stemcut::testing::ReadText(output), "previous\n");
  EXPECT_FALSE(fs::exists(dir / "out")) << "a run wrote outputs";
}

INSTANTIATE_TEST_SUITE_P(
    Cases, Reliability,
    ::testing::Values(
        // Numbers a table cannot hold: a denormal time would give a NaN slope.
        Case{"denormal_time",
             {{"t.csv",
               "trial_id,experiment,spot_diameter_mm,lateral_speed_mm_s,stem_diameter_mm,cut_time_"
               "s\n"
               "a,lateral_speed,0.5,10,2.2,4e-320\nb,lateral_speed,0.5,20,2.2,1.0\n"}},
             {"lateral", "@t.csv", "-o", "@out"},
             "t.csv:2:6 (cut_time_s)"},
        // JSON parameter sets: overflow, wrong types, duplicate keys.
        Case{"json_overflow",
             {{"p.json", "{\"schema_version\": 1e999}"}},
             {"params", "check", "@p.json"},
             "p.json"},
        Case{"json_string_version",
             {{"p.json",
               "{\"schema\": \"stemcut.params/2\", \"schema_version\": \"2\", \"fields\": {}}"}},
             {"params", "check", "@p.json"},
             "schema_version"},
        Case{"json_duplicate_key",
             {{"p.json", "{\"schema_version\": 1, \"schema_version\": 1}"}},
             {"params", "check", "@p.json"},
             "the key 'schema_version' is given twice in one object"},
        // Manifests: sections of the wrong kind, duplicate keys, documents.
        Case{"manifest_scalar_lateral",
             {{"t.csv", kTable}, {"m.yaml", Manifest("lateral: 5\n")}},
             {"run", "@m.yaml", "--no-cache"},
             "m.yaml:5"},
        Case{"manifest_scalar_fits",
             {{"t.csv", kTable},
              {"m.yaml",
               "study: s\ntables: [t.csv]\nfits: 3\noutputs: {fits: out/fits, reports: "
               "out/reports}\n"}},
             {"run", "@m.yaml", "--no-cache"},
             "m.yaml:3"},
        Case{"manifest_scalar_outputs",
             {{"t.csv", kTable},
              {"m.yaml",
               "study: s\ntables: [t.csv]\nfits:\n  - {name: f, tables: [t.csv]}\noutputs: x\n"}},
             {"run", "@m.yaml", "--no-cache"},
             "m.yaml:5"},
        Case{"manifest_duplicate_key",
             {{"t.csv", kTable}, {"m.yaml", "study: a\n" + Manifest("")}},
             {"run", "@m.yaml", "--no-cache"},
             "m.yaml:2"},
        Case{"manifest_complex_key",
             {{"t.csv", kTable}, {"m.yaml", "? [a, b]\n: 1\n" + Manifest("")}},
             {"run", "@m.yaml", "--no-cache"},
             "m.yaml:1"},
        Case{"manifest_second_document",
             {{"t.csv", kTable}, {"m.yaml", Manifest("") + "---\nstudy: t\n"}},
             {"run", "@m.yaml", "--no-cache"},
             "m.yaml"},
        Case{"manifest_scalar_videos",
             {{"t.csv", kTable}, {"m.yaml", Manifest("videos: oops\n")}},
             {"run", "@m.yaml", "--no-cache"},
             "m.yaml:5"},
        Case{"manifest_exclusion_without_reason",
             {{"t.csv", kTable},
              {"m.yaml", Manifest("checks:\n  exclude:\n    - {trial: t1, reason: \"  \"}\n")}},
             {"run", "@m.yaml", "--no-cache"},
             "an exclusion needs a written reason"},
        Case{"run_a_directory", {{"t.csv", kTable}}, {"run", "@", "--no-cache"}, "is a directory"},
        // Found by the parsers' fuzz target: YAML on which the parser's
        // document loop never ended (memory ran out), and a params.h whose
        // provenance byte is not hex (it escaped as an internal error).
        Case{"yaml_leading_comma",
             {{"m.yaml", "# a study\n,a\n"}},
             {"run", "@m.yaml", "--no-cache"},
             "m.yaml:2:1: YAML syntax error: a document cannot begin with ','"},
        Case{"yaml_junk_after_the_document",
             {{"m.yaml", "){\n emcut.params/1\",\n  \"schema_versi\": 0.7,\n}\n"}},
             {"run", "@m.yaml", "--no-cache"},
             "m.yaml"},
        Case{"header_provenance_missing",
             {{"p.h", "inline constexpr uint8_t kProvenance[16] = {0xZZ};\n"}},
             {"params", "check", "@p.h"},
             "p.h"}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

// A params.h whose provenance bytes are not hex, or do not fit a byte: the
// reader names the byte (it used to escape as an internal error, or wrap).
TEST(Reliability, AHeaderProvenanceByteMustBeAByte) {
  const fs::path dir = stemcut::testing::ScratchDir("reliability_provenance");
  const std::string header =
      stemcut::testing::ReadText(stemcut::testing::SourcePath("fits/paper/params.h"));
  const size_t at = header.find("kProvenance[16] = {");
  ASSERT_NE(at, std::string::npos);
  const size_t first = header.find("0x", at);
  for (const char* bad : {"0xZZ", "0x1FF", "12"}) {
    std::string text = header;
    text.replace(first, 4, bad);
    const std::string path = stemcut::testing::WriteText(dir / "p.h", text);
    const CliResult o = RunCli({"params", "check", path});
    EXPECT_EQ(o.code, kExitBadInput) << bad;
    EXPECT_THAT(o.err,
                HasSubstr(path + " (provenance): kProvenance byte 0: expected 0x00 to 0xff, got '" +
                          std::string(bad)))
        << o.err;
  }
  EXPECT_EQ(RunCli({"params", "check", stemcut::testing::SourcePath("fits/paper/params.h")}).code,
            0);
}

// A Matroska file cut in half decodes cleanly up to the cut; its header
// still declares the whole length, so the cut is found. A cut near the end,
// within the length allowance, is found from the Segment's declared size.
TEST(Reliability, ATruncatedMatroskaFileIsRefused) {
  const fs::path dir = stemcut::testing::ScratchDir("reliability_truncated_mkv");
  const std::string bytes = stemcut::testing::ReadText(
      stemcut::testing::SourcePath("data/videos/trial04_nopierce_30fps.mkv"));
  for (const double fraction : {0.5, 0.98}) {
    const size_t keep = static_cast<size_t>(bytes.size() * fraction);
    const std::string cut = stemcut::testing::WriteText(dir / "cut.mkv", bytes.substr(0, keep));
    const CliResult o = RunCli({"time", cut, "--no-cache", "--format", "json"});
    EXPECT_EQ(o.code, kExitBadInput);
    EXPECT_THAT(o.err, HasSubstr(cut + ": the file has " + std::to_string(keep) +
                                 " bytes but its header declares " + std::to_string(bytes.size()) +
                                 ": truncated, or still being written"))
        << o.err;
  }
  // With the Segment's size left unknown (as a live writer leaves it) the
  // cut is found from the declared duration instead.
  std::string half = bytes.substr(0, bytes.size() / 2);
  const size_t segment = half.find("\x18\x53\x80\x67");
  ASSERT_NE(segment, std::string::npos);
  const unsigned char first = static_cast<unsigned char>(half[segment + 4]);
  size_t length = 1;
  while (!(first & (0x80 >> (length - 1)))) ++length;
  half[segment + 4] = static_cast<char>(0xFF >> (length - 1));
  for (size_t i = 1; i < length; ++i) half[segment + 4 + i] = static_cast<char>(0xFF);
  const std::string open = stemcut::testing::WriteText(dir / "open.mkv", half);
  const CliResult o = RunCli({"time", open, "--no-cache", "--format", "json"});
  EXPECT_EQ(o.code, kExitBadInput);
  EXPECT_THAT(o.err, HasSubstr(open + ": the video stream ends at 1.000 s (30 frames) but the file "
                                      "declares 2.000 s: truncated, or still being written"))
      << o.err;
}

// An AVI cut short keeps its header, and FFmpeg rebuilds the missing index
// from what is left, so it decodes cleanly; the RIFF header's byte count
// finds the cut. The whole file still times.
TEST(Reliability, ATruncatedAviFileIsRefused) {
  const fs::path dir = stemcut::testing::ScratchDir("reliability_truncated_avi");
  const std::string whole = (dir / "whole.avi").string();
  ASSERT_EQ(RunCli({"synth", "video", whole, "--codec", "mjpeg", "--duration", "1.5"}).code, 0);
  const CliResult good = RunCli({"time", whole, "--no-cache", "--format", "json"});
  ASSERT_EQ(good.code, 0) << good.err;
  const std::string bytes = stemcut::testing::ReadText(whole);
  for (const double fraction : {0.5, 0.97}) {
    const size_t keep = static_cast<size_t>(bytes.size() * fraction);
    const std::string cut = stemcut::testing::WriteText(dir / "cut.avi", bytes.substr(0, keep));
    const CliResult o = RunCli({"time", cut, "--no-cache", "--format", "json"});
    EXPECT_EQ(o.code, kExitBadInput) << fraction;
    EXPECT_THAT(o.err, HasSubstr(cut + ": the file has " + std::to_string(keep) +
                                 " bytes but its header declares " + std::to_string(bytes.size()) +
                                 ": truncated, or still being written"))
        << o.err;
  }
}

// Text that is not UTF-8 (a Latin-1 "é" in a session name) is read as
// Latin-1, so every output format carries the same text and JSON is valid.
TEST(Reliability, Latin1TextBecomesTheSameUtf8InEveryFormat) {
  const fs::path dir = stemcut::testing::ScratchDir("reliability_latin1");
  const std::string table = stemcut::testing::WriteText(
      dir / "t.csv",
      "trial_id,session,experiment,spot_diameter_mm,stem_diameter_mm,pierce_time_s\n"
      "t1,caf\xe9,spot_fine,0.5,2.2,1.0\nt2,caf\xe9,spot_fine,0.5,2.2,1.1\n");
  const CliResult json = RunCli({"tabulate", table, "--format", "json"});
  ASSERT_EQ(json.code, 0) << json.err;
  EXPECT_THAT(json.out, HasSubstr("caf\xc3\xa9"));
  EXPECT_TRUE(nlohmann::json::accept(json.out));
  const CliResult csv = RunCli({"tabulate", table, "--format", "csv"});
  ASSERT_EQ(csv.code, 0) << csv.err;
  EXPECT_THAT(csv.out, HasSubstr("caf\xc3\xa9"));
}

}  // namespace
}  // namespace stemcut::cli
