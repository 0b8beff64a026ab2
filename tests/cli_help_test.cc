// Every command answers --help (exit 0, options and defaults on stdout) and
// `penrelief --version`; usage mistakes stay one line with exit 2.
#include <gtest/gtest.h>

#include <algorithm>
#include <regex>
#include <sstream>

#include "tests/support/test_util.h"

namespace penrelief {
namespace {

using test::RunPenrelief;

TEST(CliHelp, EveryCommandAnswersHelpWithItsOptions) {
  struct Case {
    const char* command;
    std::vector<const char*> mentions;
  } cases[] = {
      {"render",
       {"usage: penrelief render", "-o, --output OUT.svg", "--machine MACHINE.toml",
        "[default: the bundled machines/grbl_servo_a4.toml]"}},
      {"mesh", {"usage: penrelief mesh", "--png OUT.png", "--stats OUT.json"}},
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

TEST(CliHelp, VersionNamesTheReleaseAndTheCommit) {
  test::RunResult r = RunPenrelief({"--version"});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  // Built outside a git checkout (a tarball) it says so; the git_commit test
  // checks which of the two this source tree is.
  EXPECT_TRUE(std::regex_match(
      r.out, std::regex(R"(penrelief [0-9]+\.[0-9]+\.[0-9]+ )"
                        R"(\((git [0-9a-f]{12}(-dirty)?|not built from a git checkout)\)\n)")))
      << r.out;
  EXPECT_EQ(RunPenrelief({"-V"}).out, r.out);
}

// The commands `penrelief --help` lists, by name.
std::vector<std::string> ListedCommands() {
  test::RunResult r = RunPenrelief({"--help"});
  std::vector<std::string> names;
  std::istringstream lines(r.out.substr(r.out.find("\ncommands:\n") + 11));
  std::string line;
  while (std::getline(lines, line) && !line.empty())
    names.push_back(line.substr(2, line.find(' ', 2) - 2));
  return names;
}

TEST(CliHelp, EveryOptionOfEveryCommandHasADescription) {
  const std::vector<std::string> commands = ListedCommands();
  ASSERT_GE(commands.size(), 10u);
  for (const std::string& c : commands) {
    test::RunResult r = RunPenrelief({c, "--help"});
    ASSERT_EQ(r.exitCode, 0) << c << ": " << r.err;
    EXPECT_NE(r.out.find("\n\n"), r.out.find("\noptions:")) << c << " has no summary";
    std::istringstream lines(r.out.substr(r.out.find("\noptions:\n") + 10));
    std::string line;
    int options = 0;
    // "  -o, --output OUT.svg  the drawing ...": two spaces, then a description.
    while (std::getline(lines, line)) {
      ++options;
      EXPECT_TRUE(std::regex_match(line, std::regex(R"(  -\S.*\S  +\S.*)"))) << c << ": " << line;
    }
    EXPECT_GE(options, 1) << c;
  }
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
