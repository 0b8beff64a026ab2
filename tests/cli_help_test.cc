// Every command answers --help (exit 0, options and defaults on stdout) and
// `penrelief --version`; usage mistakes stay one line with exit 2.
#include <gtest/gtest.h>

#include <algorithm>

#include "tests/test_util.h"

namespace penrelief {
namespace {

using test::RunPenrelief;

TEST(CliHelp, EveryCommandAnswersHelpWithItsOptions) {
  struct Case {
    const char* command;
    std::vector<const char*> mentions;
  } cases[] = {
      {"render",
       {"usage: penrelief render", "-o, --output PATH", "--machine PATH",
        "[default: machines/grbl_servo_a4.toml]"}},
      {"mesh", {"usage: penrelief mesh", "--png PATH", "--stats PATH"}},
      {"toolpath",
       {"usage: penrelief toolpath", "--order-passes N", "[default: 32]", "--no-ink-joins",
        "--travel"}},
      {"simulate", {"usage: penrelief simulate", "--speed F", "--pty"}},
      {"plot", {"usage: penrelief plot", "--port DEVICE", "--resume", "--send-and-wait"}},
      {"ports", {"usage: penrelief ports"}},
      {"demo", {"usage: penrelief demo", "--out DIR", "[default: out]"}},
  };
  for (const Case& c : cases) {
    for (const char* flag : {"--help", "-h"}) {
      test::RunResult r = RunPenrelief({c.command, flag});
      EXPECT_EQ(r.exitCode, 0) << c.command << " " << flag << ": " << r.err;
      EXPECT_EQ(r.err, "") << c.command;
      EXPECT_NE(r.out.find("options:"), std::string::npos) << r.out;
      EXPECT_NE(r.out.find("-h, --help"), std::string::npos) << r.out;
      for (const char* m : c.mentions)
        EXPECT_NE(r.out.find(m), std::string::npos) << c.command << " lacks " << m << ":\n"
                                                    << r.out;
    }
  }
  // --help wins over missing arguments.
  EXPECT_EQ(RunPenrelief({"toolpath", "--help"}).exitCode, 0);
  EXPECT_EQ(RunPenrelief({"render", "scenes/zion.toml", "--help"}).exitCode, 0);
}

TEST(CliHelp, VersionNamesTheRelease) {
  test::RunResult r = RunPenrelief({"--version"});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.out.rfind("penrelief ", 0), 0u) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_NE(r.out.find('.'), std::string::npos) << r.out;
}

TEST(CliHelp, UsageErrorsAreOneLineWithExitTwo) {
  const std::vector<std::vector<std::string>> bad = {
      {"toolpath", "in.json", "-o", "x.gcode", "--bogus"},
      {"toolpath", "in.json", "-o"},
      {"toolpath", "a.json", "b.json", "-o", "x.gcode"},
      {"mesh", "-o", "x.ply"},
      {"plot", "job.gcode", "--baud"},
  };
  for (const auto& args : bad) {
    test::RunResult r = RunPenrelief(args);
    EXPECT_EQ(r.exitCode, 2) << args[0] << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("usage: penrelief " + args[0]), std::string::npos) << r.err;
  }
  test::RunResult r = RunPenrelief({"toolpath", "in.json", "-o", "x.gcode", "--bogus"});
  EXPECT_NE(r.err.find("unknown option '--bogus'"), std::string::npos) << r.err;
}

TEST(CliHelp, InlineValuesAndAliasesParse) {
  // A missing input is a data error (1), reached only when the options parsed.
  test::RunResult r = RunPenrelief(
      {"toolpath", "/nonexistent/in.json", "--output=/tmp/x.gcode", "--order-passes=0"});
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_NE(r.err.find("/nonexistent/in.json"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace penrelief
