// penrelief toolpath on hostile input through the real binary: no crash, one
// line naming the limit and its option, no output left, no terminal controls.
#include <gtest/gtest.h>

#include <algorithm>

#include "tests/support/test_util.h"

namespace penrelief {
namespace {

void ExpectOneLineRefusal(const test::RunResult& r, const std::string& mention) {
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.find('\x1b'), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(mention), std::string::npos) << r.err;
}

TEST(CliHostile, ElevenThousandNestedGroupsAreRefusedNotACrash) {
  test::ScratchDir dir;
  std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"10mm\" height=\"10mm\">";
  for (int i = 0; i < 11000; ++i) svg += "<g>";
  for (int i = 0; i < 11000; ++i) svg += "</g>";
  svg += "</svg>";
  std::string in = dir.Write("deep.svg", svg), out = dir.File("j.gcode");
  test::RunResult r = test::RunPenrelief({"toolpath", in, "-o", out}, 60);
  ExpectOneLineRefusal(r, "nest deeper than the limit of 256 (raise it with --max-depth)");
  EXPECT_FALSE(test::FileExists(out));
  // The option changes the limit: the same file then reads (and has nothing to draw).
  r = test::RunPenrelief({"toolpath", in, "-o", out, "--max-depth", "20000"}, 60);
  EXPECT_EQ(r.err.find("nest deeper"), std::string::npos) << r.err;
}

TEST(CliHostile, DeepJsonIsRefusedNotACrash) {
  test::ScratchDir dir;
  std::string json =
      "{\"page_mm\": [10, 10], \"x\": " + std::string(140000, '[') + std::string(140000, ']') + "}";
  std::string in = dir.Write("deep.json", json), out = dir.File("j.gcode");
  test::RunResult r = test::RunPenrelief({"toolpath", in, "-o", out}, 60);
  ExpectOneLineRefusal(r, "nest deeper than the limit of 256 (raise it with --max-depth)");
  EXPECT_FALSE(test::FileExists(out));
}

TEST(CliHostile, ControlCharactersInQuotedInputAreEscaped) {
  test::ScratchDir dir;
  std::string in =
      dir.Write("esc.svg",
                "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"10mm\" height=\"10mm\">\n"
                "<line x2=\"1\" stroke-width=\"\x1b[2J\x1b[31mgotcha\nsecond line\"/></svg>");
  test::RunResult r = test::RunPenrelief({"toolpath", in, "-o", dir.File("j.gcode")}, 60);
  ExpectOneLineRefusal(r, "bad stroke-width \"\\x1b[2J\\x1b[31mgotcha\\x0asecond line\"");
}

TEST(CliHostile, LimitOptionsAreCheckedAndNamed) {
  test::RunResult r =
      test::RunPenrelief({"toolpath", "x.json", "-o", "/tmp/x.gcode", "--max-points", "lots"});
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_NE(r.err.find("--max-points \"lots\" is not a whole number"), std::string::npos) << r.err;
  test::ScratchDir dir;
  std::string in =
      dir.Write("big.json", "{\"page_mm\": [10, 10], \"strokes\": []}" + std::string(2 << 20, ' '));
  r = test::RunPenrelief({"toolpath", in, "-o", dir.File("j.gcode"), "--max-input-mb", "1"});
  ExpectOneLineRefusal(r, "over the input limit of 1048576 bytes (raise it with --max-input-mb)");
}

}  // namespace
}  // namespace penrelief

namespace penrelief {
namespace {

TEST(CliHostile, GeometryThatOverflowsIsNamedNotPrintedAsNan) {
  test::ScratchDir dir;
  std::string in = dir.Write("nan.svg",
                             "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"10mm\" "
                             "height=\"10mm\" viewBox=\"0 0 10 10\"><g transform=\"scale(1e200) "
                             "scale(1e200)\"><line x1=\"1\" x2=\"-1\"/></g></svg>");
  test::RunResult r = test::RunPenrelief({"toolpath", in, "-o", dir.File("j.gcode")}, 60);
  EXPECT_EQ(r.exitCode, 1) << r.err;
  EXPECT_EQ(r.err.find("nan"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("line 1 of the drawing has a point (vertex 1) that is not a finite number"),
            std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace penrelief
