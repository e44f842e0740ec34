// stemcut push and status: clear errors for a missing port, something that is
// not a serial port, a controller that does not answer, and a file the host
// refuses before anything is sent.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <sstream>

#include "run_cli.h"
#include "stemcut/cli/cli.h"
#include "stemcut/params/schema.h"
#include "test_util.h"

namespace stemcut::cli {
namespace {

using stemcut::testing::CliResult;
using stemcut::testing::RunCli;

const std::string kParams = stemcut::testing::SourcePath("fits/paper/params.bin");

TEST(DeviceCommands, AMissingPortIsBadInputNamingIt) {
  const CliResult r = RunCli({"status", "--port", "/dev/no-such-port"});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_NE(r.err.find("/dev/no-such-port: cannot open the serial port"), std::string::npos)
      << r.err;
}

TEST(DeviceCommands, AFileThatIsNotATerminalIsRefused) {
  const CliResult r = RunCli({"push", kParams, "--port", "/dev/null", "--allow-unconfirmed"});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_NE(r.err.find("/dev/null: not a serial port"), std::string::npos) << r.err;
}

TEST(DeviceCommands, AControllerThatDoesNotAnswerTimesOut) {
  // A pseudo-terminal with nobody on the other end.
  const int master = posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  ASSERT_EQ(grantpt(master), 0);
  ASSERT_EQ(unlockpt(master), 0);
  const std::string slave = ptsname(master);
  const CliResult r = RunCli({"status", "--port", slave, "--timeout-ms", "50", "--attempts", "2"});
  close(master);
  EXPECT_EQ(r.code, kExitDevice);
  EXPECT_NE(r.err.find("no reply to command 0x08 after 2 attempts of 50 ms"), std::string::npos)
      << r.err;
}

// The paper's set was tuned with placeholder optics (values_confirmed 0 in
// the file's own bytes): push refuses it before it opens the port, unless
// told; a set marked confirmed goes on to the port.
TEST(DeviceCommands, AnUnconfirmedSetIsRefusedUnlessAllowed) {
  const std::string blob = stemcut::testing::ReadText(kParams);
  const params::FieldSpec* confirmed = params::FindField("values_confirmed");
  ASSERT_NE(confirmed, nullptr);
  ASSERT_EQ(blob.at(params::kHeaderSize + params::PayloadSize() - params::kProvenanceSize - 1),
            '\0');
  CliResult r = RunCli({"push", kParams, "--port", "/dev/no-such-port"});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_NE(r.err.find("params.bin: values_confirmed is 0"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--allow-unconfirmed"), std::string::npos) << r.err;
  r = RunCli({"push", kParams, "--port", "/dev/no-such-port", "--allow-unconfirmed"});
  EXPECT_NE(r.err.find("/dev/no-such-port: cannot open the serial port"), std::string::npos)
      << r.err;
  r = RunCli({"push", stemcut::testing::SourcePath("data/sim/paper_demo_params.json"), "--port",
              "/dev/no-such-port"});
  EXPECT_NE(r.err.find("/dev/no-such-port: cannot open the serial port"), std::string::npos)
      << r.err;
  // params check says so too.
  r = RunCli({"params", "check", kParams});
  EXPECT_EQ(r.code, kExitOk);
  EXPECT_NE(r.out.find("values_confirmed is 0"), std::string::npos) << r.out;
  r = RunCli({"params", "check", stemcut::testing::SourcePath("data/sim/paper_demo_params.json")});
  EXPECT_EQ(r.out.find("values_confirmed"), std::string::npos) << r.out;
}

TEST(DeviceCommands, ACorruptedFileIsRefusedBeforeAnythingIsSent) {
  const auto dir = stemcut::testing::ScratchDir("push_corrupted");
  std::string blob = stemcut::testing::ReadText(kParams);
  blob[20] ^= 0x55;
  const std::string path = stemcut::testing::WriteText(dir / "bad.bin", blob);
  const CliResult r = RunCli({"push", path, "--port", "/dev/no-such-port"});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_NE(r.err.find("bad.bin: CRC-32 mismatch"), std::string::npos) << r.err;
}

TEST(DeviceCommands, OutOfRangeLinkOptionsAreBadInput) {
  const CliResult r = RunCli({"status", "--port", "/dev/null", "--timeout-ms", "0"});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_NE(r.err.find("status: error: --timeout-ms: expected 1 to 60000 ms"), std::string::npos)
      << r.err;
}

// A bad targets file is bad input, named with its line and column, before
// anything is sent (the port is never opened).
TEST(DeviceCommands, BadTargetsFilesAreRefusedBeforeAnythingIsSent) {
  const auto dir = stemcut::testing::ScratchDir("targets_bad");
  struct Case {
    const char* text;
    const char* expected;
  } cases[] = {
      {"x,y,z\n1,2,3\n", ":1: expected the header 'x_mm,y_mm,z_bottom_mm,z_top_mm'"},
      {"x_mm,y_mm,z_bottom_mm,z_top_mm\n100,150,nan,190\n",
       ":2:3 (z_bottom_mm): expected a finite number"},
      {"x_mm,y_mm,z_bottom_mm,z_top_mm\n100,150,190,150\n",
       ":2:4 (z_top_mm): expected z_top_mm at or above z_bottom_mm"},
  };
  int i = 0;
  for (const Case& c : cases) {
    const std::string path =
        stemcut::testing::WriteText(dir / ("t" + std::to_string(i++) + ".csv"), c.text);
    for (const char* command : {"targets", "harvest"}) {
      const CliResult r = RunCli({command, path, "--port", "/dev/no-such-port"});
      EXPECT_EQ(r.code, kExitBadInput) << c.text;
      EXPECT_NE(r.err.find(path + c.expected), std::string::npos) << r.err;
    }
  }
  // An empty list is a list (it clears the controller's), but nothing to harvest.
  const std::string empty =
      stemcut::testing::WriteText(dir / "empty.csv", "x_mm,y_mm,z_bottom_mm,z_top_mm\n");
  const CliResult none = RunCli({"harvest", empty, "--port", "/dev/no-such-port"});
  EXPECT_EQ(none.code, kExitBadInput);
  EXPECT_NE(none.err.find(empty + ": no targets to harvest"), std::string::npos) << none.err;
  std::string many = "x_mm,y_mm,z_bottom_mm,z_top_mm\n";
  for (int k = 0; k < 33; ++k) many += std::to_string(10 + k) + ",150,150,190\n";
  const std::string path = stemcut::testing::WriteText(dir / "many.csv", many);
  const CliResult r = RunCli({"targets", path, "--port", "/dev/no-such-port"});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_NE(r.err.find("33 targets: the controller takes at most 32"), std::string::npos) << r.err;
}

TEST(DeviceCommands, ControlTakesOnlyTheFourCommands) {
  const CliResult r = RunCli({"control", "launch", "--port", "/dev/null"});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_NE(r.err.find("launch"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace stemcut::cli
