// penrelief toolpath and render --gcode end to end: the real binary on a
// stroke dump, an SVG and damaged inputs.
#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "machine/profile.h"
#include "tests/support/test_util.h"
#include "toolpath/toolpath.h"

namespace penrelief {
namespace {

const char* kDump =
    "{\"page_mm\": [100, 80], \"width_unit\": \"pt\", \"strokes\": [\n"
    " {\"class\": \"form-lines\", \"points\": [[10, 10, 3], [60, 10, 3], [60, 40, 1]]},\n"
    " {\"class\": \"silhouettes\", \"points\": [[20, 70, 1.5], [90, 70, 1.5]]}]}\n";

TEST(CliToolpath, DumpToGcodePlanAndStats) {
  test::ScratchDir dir;
  std::string in = dir.Write("d.json", kDump);
  test::RunResult r = test::RunPenrelief(
      {"toolpath", in, "--machine", "machines/grbl_servo_a4.toml", "-o", dir.File("j.gcode"),
       "--svg", dir.File("plan.svg"), "--travel", "--stats", dir.File("s.json")});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::string gcode = ReadFile(dir.File("j.gcode"));
  EXPECT_NE(gcode.find("G21 G90"), std::string::npos);
  EXPECT_NE(gcode.find("M3 S1000"), std::string::npos);
  std::string plan = ReadFile(dir.File("plan.svg"));
  EXPECT_NE(plan.find("pen-up moves"), std::string::npos);
  std::string stats = ReadFile(dir.File("s.json"));
  EXPECT_NE(stats.find("\"final_order\""), std::string::npos);
  // The 3 pt stroke fitted to A4 (scale 1.9) is wider than the pen: passes.
  machine::MachineProfile m = machine::LoadMachine(machine::DefaultMachinePath());
  EXPECT_GT(toolpath::PenDownPolylines(gcode, m).size(), 0u);
}

TEST(CliToolpath, SvgInput) {
  test::ScratchDir dir;
  std::string in =
      dir.Write("d.svg",
                "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"100mm\" height=\"100mm\" "
                "viewBox=\"0 0 100 100\"><path d=\"M10 10 L90 10 L90 90\" stroke=\"black\" "
                "stroke-width=\"0.3\" fill=\"none\"/><circle cx=\"50\" cy=\"50\" r=\"20\" "
                "stroke=\"black\" stroke-width=\"0.3\" fill=\"none\"/></svg>\n");
  test::RunResult r = test::RunPenrelief({"toolpath", in, "-o", dir.File("j.gcode")});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  machine::MachineProfile m = machine::LoadMachine(machine::DefaultMachinePath());
  EXPECT_EQ(toolpath::PenDownPolylines(ReadFile(dir.File("j.gcode")), m).size(), 2u);
}

TEST(CliToolpath, BadInputsFailCleanlyWithoutOutput) {
  test::ScratchDir dir;
  std::string good = dir.Write("d.json", kDump);
  std::string out = dir.File("j.gcode");
  struct Case {
    std::vector<std::string> args;
    int code;
    std::string says;
  } cases[] = {
      {{"toolpath", dir.File("missing.json"), "-o", out}, 1, "missing.json"},
      {{"toolpath",
        dir.Write("bad.json", "{\"page_mm\": [1, 2], \"strokes\": [{\"points\": [[1]]}]}"), "-o",
        out},
       1,
       "bad.json: strokes[0].points[0]"},
      {{"toolpath", dir.Write("g.svg", "<svg><path d=\"L 1 2\"/></svg>"), "-o", out}, 1, "g.svg"},
      {{"toolpath", good, "--machine", dir.Write("m.toml", "[area]\nwidth_mm = 100\n"), "-o", out},
       2,
       "m.toml"},
      {{"toolpath", good, "--machine",
        dir.Write("n.toml",
                  "[area]\nwidth_mm = 100\nheight_mm = 100\n"
                  "[pen]\nwidth_mm = 0.3\nspeed = 3\n"),
        "-o", out},
       2,
       "pen.speed"},
      {{"toolpath", good, "--order-passes", "-1", "-o", out}, 2, "--order-passes"},
      {{"toolpath", good, "--order-passes", "1.5", "-o", out}, 2, "--order-passes"},
      {{"toolpath", good, "-o", dir.File("nofolder/j.gcode")}, 2, "nofolder"},
      {{"toolpath", good}, 2, "-o"},
  };
  for (const Case& c : cases) {
    test::RunResult r = test::RunPenrelief(c.args);
    EXPECT_EQ(r.exitCode, c.code) << c.args[1] << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(test::FileExists(out)) << c.args[1];
  }
}

TEST(CliToolpath, PageThatDoesNotFitIsRefusedWithFitNone) {
  test::ScratchDir dir;
  std::string m = ReadFile(test::SourcePath("machines/grbl_servo_a4.toml"));
  m.replace(m.find("fit = \"fit\""), 11, "fit = \"none\"");
  std::string machine = dir.Write("m.toml", m);
  std::string in = dir.Write(
      "d.json",
      "{\"page_mm\": [400, 300], \"strokes\": [{\"points\": [[1, 1, 1], [399, 299, 1]]}]}");
  test::RunResult r =
      test::RunPenrelief({"toolpath", in, "--machine", machine, "-o", dir.File("j.gcode")});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("does not fit"), std::string::npos) << r.err;
  EXPECT_FALSE(test::FileExists(dir.File("j.gcode")));
}

TEST(CliRender, GcodeForTheWholeChain) {
  test::ScratchDir dir;
  // Figure 13 at 480 x 300 px keeps the test quick.
  std::string scene = dir.Write("s.toml", "extends = \"" + test::SourcePath("scenes/fig13.toml") +
                                              "\"\n[view]\nwidth_px = 480\nheight_px = 300\n");
  test::RunResult r =
      test::RunPenrelief({"render", scene, "-o", dir.File("f.svg"), "--gcode", dir.File("f.gcode"),
                          "--machine", "machines/grbl_servo_a3.toml", "--plan",
                          dir.File("plan.svg"), "--stats", dir.File("s.json")});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("penrelief toolpath:"), std::string::npos);
  std::string stats = ReadFile(dir.File("s.json"));
  EXPECT_NE(stats.find("grbl_servo_a3.toml"), std::string::npos);
  EXPECT_TRUE(test::FileExists(dir.File("plan.svg")));
  machine::MachineProfile m = machine::LoadMachine(test::SourcePath("machines/grbl_servo_a3.toml"));
  EXPECT_GT(toolpath::PenDownPolylines(ReadFile(dir.File("f.gcode")), m).size(), 10u);
}

}  // namespace
}  // namespace penrelief
