// The command line, in process: exit codes, help, hints, formats.
#include "stemcut/cli/cli.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "run_cli.h"
#include "stemcut/cli/commands.h"
#include "stemcut/models/all_models.h"
#include "stemcut/plant/plant.h"
#include "test_util.h"

namespace stemcut::cli {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

using stemcut::testing::CliResult;
using stemcut::testing::RunCli;

TEST(Cli, VersionHelpAndUnknownCommands) {
  CliResult r = RunCli({"--version"});
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, StartsWith("stemcut 0.1.0 (commit "));
  r = RunCli({"help"});
  EXPECT_EQ(r.code, 0);
  for (const Subcommand& c : Commands()) EXPECT_THAT(r.out, HasSubstr(std::string(c.name)));
  r = RunCli({"tabluate"});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_EQ(r.err,
            "stemcut: 'tabluate' is not a stemcut command; did you mean 'tabulate'? See 'stemcut "
            "help'.\n");
  r = RunCli({});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_THAT(r.err, HasSubstr("usage: stemcut <command>"));
  EXPECT_EQ(SuggestCommand("lat"), "lateral");
  EXPECT_EQ(SuggestCommand("zzzzzzzz"), "");
}

TEST(Cli, EveryCommandHasHelp) {
  for (const Subcommand& c : Commands()) {
    if (c.name == "help" || c.name == "version") continue;
    const CliResult r = RunCli({std::string(c.name), "--help"});
    EXPECT_EQ(r.code, 0) << c.name;
    // The usage line names the command as a user types it.
    EXPECT_THAT(r.out, HasSubstr("Usage: stemcut " + std::string(c.name))) << c.name;
    // ... and ends with the table's example, which runs that command.
    EXPECT_THAT(r.out, HasSubstr("\nExample:\n  stemcut " + std::string(c.name) + " ")) << c.name;
    EXPECT_EQ(c.example.substr(0, 8 + c.name.size() + 1), "stemcut " + std::string(c.name) + " ");
    EXPECT_EQ(RunCli({"help", std::string(c.name)}).out, r.out);
  }
  const CliResult help = RunCli({"help", "--help"});
  EXPECT_EQ(help.code, 0);
  EXPECT_THAT(help.out, HasSubstr("usage: stemcut help [COMMAND]"));
  const CliResult r = RunCli({"synth", "study", "--help"});
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("--curve"));
}

// The name tables reach the command line: every model is in `fit --help` and
// fits under its name; every simulated fault is in `sim --help` and runs.
TEST(Cli, EveryModelAndFaultIsInTheHelpAndAccepted) {
  const std::string fit_help = RunCli({"fit", "--help"}).out;
  const std::string table = stemcut::testing::SourcePath("data/paper/table2_spot_coarse.csv");
  for (const auto& m : stemcut::models::AllModels()) {
    EXPECT_THAT(fit_help, HasSubstr(std::string(m.name))) << m.name;
    const CliResult r = RunCli(
        {"fit", table, "--model", std::string(m.name), "--bootstrap", "0", "--format", "json"});
    EXPECT_EQ(r.code, 0) << m.name << ": " << r.err;
  }
  for (const auto& m : stemcut::models::ReferenceModels())
    EXPECT_THAT(fit_help, HasSubstr(std::string(m.name)));
  const std::string sim_help = RunCli({"sim", "--help"}).out;
  for (const stemcut::plant::Fault f : stemcut::plant::kAllFaults) {
    const std::string name = stemcut::plant::ToString(f);
    EXPECT_THAT(sim_help, HasSubstr(name));
    const CliResult r = RunCli({"sim", "--fault", name, "--format", "csv"});
    EXPECT_NE(r.code, kExitBadInput) << name << ": " << r.err;
  }
}

TEST(Cli, UsageErrorsExitTwo) {
  CliResult r = RunCli({"tabulate"});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_THAT(r.err, HasSubstr("stemcut tabulate: error: FILE is required"));
  r = RunCli({"tabulate", stemcut::testing::SourcePath("data/paper/table2_spot_coarse.csv"),
              "--format", "xml"});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_THAT(r.err, HasSubstr("--format"));
  r = RunCli({"tabulate", "/no/such/file.csv"});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_THAT(r.err, HasSubstr("/no/such/file.csv"));
  r = RunCli({"lateral", stemcut::testing::SourcePath("data/paper/table1_lateral_speed.csv"),
              "--alpha", "2"});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_EQ(r.err, "stemcut lateral: error: alpha must be in (0, 1), got 2\n");
}

TEST(Cli, TabulateJsonCarriesTheVocabulary) {
  const CliResult r =
      RunCli({"tabulate", stemcut::testing::SourcePath("data/paper/table2_spot_coarse.csv"),
              "--format", "json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j["rows"].is_array());
  ASSERT_EQ(j["rows"].size(), 7u);
  for (const char* field : {"session", "experiment", "spot_diameter_mm", "n", "stem_diameter_mm",
                            "pierce_time_s", "pierce_velocity_mm_s", "pierce_constant_mm2_s",
                            "pierce_constant_mm2_s_sd", "pierce_constant_mm2_s_ci95_lo",
                            "pierce_constant_mm2_s_recomputed", "pierce_constant_mm2_s_agrees"}) {
    EXPECT_TRUE(j["rows"][0].contains(field)) << field;
  }
  EXPECT_EQ(j["rows"][0]["pierce_constant_mm2_s_agrees"], false);
  EXPECT_EQ(j["flags"].size(), 1u);
  EXPECT_THAT(r.err, HasSubstr("note:"));
}

TEST(Cli, TabulateCsvPerTrialAndOutputFile) {
  const auto dir = stemcut::testing::ScratchDir("cli_output");
  const std::string study = (dir / "study.csv").string();
  CliResult r = RunCli({"synth", "study", "--curve", "gamma:c_star_mm2_s=1.5,d_star_mm=0.9,n=3",
                        "--spots", "0.5,0.9,1.3", "--trials", "4", "--seed", "3", "-o", study});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  r = RunCli({"tabulate", study, "--per-trial"});
  ASSERT_EQ(r.code, 0) << r.err;
  // The summary's 3 settings, then the 12 trials, under one header.
  EXPECT_THAT(
      r.out,
      StartsWith(
          "level,trial_id,session,experiment,spot_diameter_mm,lateral_speed_mm_s,n,source,"));
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1 + 3 + 12);
  EXPECT_THAT(r.out, HasSubstr("\nsetting,,synth,spot_fine,0.9,,4,trials,"));
  EXPECT_THAT(r.out, HasSubstr("\ntrial,T0005,synth,spot_fine,0.9,,1,trial,"));
  const std::string md = (dir / "table.md").string();
  r = RunCli({"tabulate", study, "--format", "md", "--output", md});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(stemcut::testing::ReadText(md), HasSubstr("mean ± sd [95% CI]"));
}

// tabulate lists the data checks of the pierce trials as fit does: a trial
// whose pierce time was typed in ms is flagged on stderr and in the JSON.
TEST(Cli, TabulateListsTheDataFlags) {
  const auto dir = stemcut::testing::ScratchDir("cli_tabulate_flags");
  std::string table =
      "trial_id,session,experiment,spot_diameter_mm,stem_diameter_mm,pierce_time_s\n";
  const double spots[] = {0.5, 0.7, 0.9, 1.1, 1.3};
  const double scatter[] = {0.97, 1.0, 1.03};
  int id = 0;
  for (double d : spots) {
    for (double s : scatter) {
      const double t = 2.2 * d / (1.5 * std::exp(-std::pow(std::log(d / 0.9), 2)) * s);
      table += "t" + std::to_string(id) + ",s1,spot_fine," + std::to_string(d) + ",2.2," +
               std::to_string(id == 4 ? t * 1000.0 : t) + "\n";
      ++id;
    }
  }
  const std::string file = stemcut::testing::WriteText(dir / "trials.csv", table);
  CliResult r = RunCli({"tabulate", file});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("stemcut tabulate: flag: implausible_duration: trial t4: "));
  EXPECT_THAT(r.err, HasSubstr("stemcut tabulate: flag: trial_outlier: trial t4: "));
  EXPECT_THAT(r.err, ::testing::Not(HasSubstr("trial t3:")));
  r = RunCli({"tabulate", file, "--format", "json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto flags = nlohmann::json::parse(r.out).at("data_flags");
  ASSERT_EQ(flags.size(), 2u);
  EXPECT_EQ(flags[0].at("item"), "t4");
}

TEST(Cli, LateralOnPaperTableOne) {
  const CliResult r =
      RunCli({"lateral", stemcut::testing::SourcePath("data/paper/table1_lateral_speed.csv"),
              "--format", "json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["groups"].size(), 2u);
  EXPECT_TRUE(j["groups"][0]["slope"].is_number());
  EXPECT_TRUE(j["groups"][0]["slope_ci95_lo"].is_number());
  EXPECT_TRUE(j["groups"][0]["slope_p_value"].is_number());
  EXPECT_THAT(j["verdict"].get<std::string>(), HasSubstr("no significant linear effect"));
}

TEST(Cli, CommandFunctionsRunWithoutArgv) {
  std::ostringstream out, err;
  Context ctx{out, err};
  TabulateOptions options;
  options.files = {stemcut::testing::SourcePath("data/paper/table3_spot_fine.csv")};
  options.format = OutputFormat::kMd;
  EXPECT_EQ(RunTabulate(options, ctx), 0) << err.str();
  EXPECT_THAT(out.str(), HasSubstr("| 0.9 | 10 | 2.2 | 1.47 | 1.49 | 1.36 | agrees |"));
  options.files.clear();
  std::string error;
  EXPECT_FALSE(options.Validate(&error));
  EXPECT_EQ(RunTabulate(options, ctx), kExitBadInput);
}

}  // namespace
}  // namespace stemcut::cli

namespace stemcut::cli {
namespace {

TEST(CliFit, PaperTablesJointJsonAndBadInput) {
  CliResult r = RunCli({"fit", stemcut::testing::SourcePath("data/paper/table2_spot_coarse.csv"),
                        stemcut::testing::SourcePath("data/paper/table3_spot_fine.csv"), "--joint",
                        "--model", "lognormal", "--bootstrap", "100", "--format", "json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["best"], "lognormal");
  const auto& m = j["models"][0];
  EXPECT_EQ(m["sessions"].size(), 2u);
  EXPECT_EQ(m["sessions"][1]["session"], "paper_fine");
  EXPECT_LT(m["sessions"][1]["factor"].get<double>(), 1.0) << "the fine sweep's level is lower";
  const auto& ci = m["optimum"]["spot_diameter_mm"]["ci95"];
  EXPECT_LT(ci[0].get<double>(), m["optimum"]["spot_diameter_mm"]["value"].get<double>());
  EXPECT_EQ(m["bootstrap"]["method"], "rows");

  r = RunCli({"fit", stemcut::testing::SourcePath("data/paper/table2_spot_coarse.csv"), "--model",
              "cubic"});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_THAT(r.err, HasSubstr("unknown model 'cubic'"));
  r = RunCli({"fit", stemcut::testing::SourcePath("data/paper/table1_lateral_speed.csv")});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_THAT(r.err, HasSubstr("no pierce trials to fit"));
}

}  // namespace
}  // namespace stemcut::cli

namespace stemcut::cli {
namespace {

TEST(CliTune, TuneExportAndCheckThePaperSet) {
  const auto dir = stemcut::testing::ScratchDir("cli_tune");
  const std::string tuned = (dir / "tuned.json").string();
  CliResult r =
      RunCli({"tune", "--fit", stemcut::testing::SourcePath("fits/paper/joint.json"), "--optics",
              stemcut::testing::SourcePath("data/config/optics.yaml"), "--harvester",
              stemcut::testing::SourcePath("data/config/harvester.yaml"), "--cut",
              stemcut::testing::SourcePath("data/paper/table1_lateral_speed.csv"),
              stemcut::testing::SourcePath("data/paper/harvest_demo.csv"), "--format", "json", "-o",
              tuned});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("placeholders"));
  r = RunCli({"export", tuned, "--out-dir", dir.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* name : {"params.bin", "params.json", "params.h"}) {
    r = RunCli({"params", "check", (dir / name).string()});
    EXPECT_EQ(r.code, 0) << name << ": " << r.err;
    EXPECT_THAT(r.out, HasSubstr(": ok ("));
  }
  r = RunCli({"params", "show", (dir / "params.bin").string()});
  EXPECT_THAT(r.out, HasSubstr("| laser_on_time_limit_s |"));
  // A corrupted blob: exit 2, the reason on stderr.
  std::string blob = stemcut::testing::ReadText(dir / "params.bin");
  blob[20] = static_cast<char>(blob[20] ^ 0x01);
  stemcut::testing::WriteText(dir / "bad.bin", blob);
  r = RunCli({"params", "check", (dir / "bad.bin").string()});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_THAT(r.err, HasSubstr("bad.bin: CRC-32 mismatch (corrupted)"));
  stemcut::testing::WriteText(dir / "short.bin", blob.substr(0, 30));
  r = RunCli({"params", "check", (dir / "short.bin").string()});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_THAT(r.err, HasSubstr("too short"));
}

}  // namespace
}  // namespace stemcut::cli

namespace stemcut::cli {
namespace {

TEST(CliFit, SessionAndExperimentFiltersSelectThePoints) {
  const CliResult r =
      RunCli({"fit", stemcut::testing::SourcePath("data/paper/table2_spot_coarse.csv"),
              stemcut::testing::SourcePath("data/paper/table3_spot_fine.csv"), "--session",
              "paper_fine", "--model", "rational", "--no-profile", "--format", "json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["data"]["n_points"], 6);
  EXPECT_EQ(j["data"]["sessions"], nlohmann::json::array({"paper_fine"}));
  const CliResult none =
      RunCli({"fit", stemcut::testing::SourcePath("data/paper/table2_spot_coarse.csv"),
              "--experiment", "spot_fine"});
  EXPECT_EQ(none.code, kExitBadInput);
  EXPECT_THAT(none.err, HasSubstr("no pierce trials to fit"));
}

}  // namespace
}  // namespace stemcut::cli

namespace stemcut::cli {
namespace {

// Flat C_p (the pierce time grows in proportion to the spot diameter): the
// fit says there is no optimum, exits 0, and tune refuses to place the lens
// from it.
TEST(CliFit, FlatDataGiveNoOptimumAndTuneRefusesThem) {
  const auto dir = stemcut::testing::ScratchDir("cli_flat");
  std::string table = "trial_id,experiment,spot_diameter_mm,stem_diameter_mm,pierce_time_s\n";
  const double wobble[] = {1.0, 1.08, 0.93, 1.03, 0.97, 1.05};
  int id = 0;
  for (double d : {0.3, 0.5, 0.7, 1.0, 1.4, 2.0}) {
    for (double w : wobble)
      table += "t" + std::to_string(id++) + ",spot_fine," + std::to_string(d) + ",2.2," +
               std::to_string(2.2 * d / 1.3 * w) + "\n";
  }
  const std::string csv = stemcut::testing::WriteText(dir / "flat.csv", table);
  const std::string fit = (dir / "flat.json").string();
  CliResult r = RunCli({"fit", csv, "--format", "json", "-o", fit});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("stemcut fit: no "));
  const auto j = nlohmann::json::parse(stemcut::testing::ReadText(fit));
  EXPECT_TRUE(j["best"].is_null());
  EXPECT_THAT(j["reason"].get<std::string>(), StartsWith("no "));
  r = RunCli({"fit", csv});
  EXPECT_THAT(r.out, HasSubstr("No optimum: no "));
  r = RunCli({"tune", "--fit", fit, "--optics",
              stemcut::testing::SourcePath("data/config/optics.yaml"), "--harvester",
              stemcut::testing::SourcePath("data/config/harvester.yaml"), "--cut",
              stemcut::testing::SourcePath("data/paper/table1_lateral_speed.csv"), "-o",
              (dir / "tuned.json").string()});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_THAT(r.err,
              HasSubstr("flat.json (best): the fit gives no optimum to place the lens from: no "));
  EXPECT_FALSE(std::filesystem::exists(dir / "tuned.json"));
  r = RunCli({"tune", "--fit", fit, "--model", "constant", "--optics",
              stemcut::testing::SourcePath("data/config/optics.yaml"), "--harvester",
              stemcut::testing::SourcePath("data/config/harvester.yaml"), "--cut",
              stemcut::testing::SourcePath("data/paper/table1_lateral_speed.csv")});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_THAT(r.err, HasSubstr("model 'constant' has no optimum"));
}

}  // namespace
}  // namespace stemcut::cli
