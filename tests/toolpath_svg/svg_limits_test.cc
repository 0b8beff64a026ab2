// Hostile SVG: deep nesting, entity expansion, <use> fan-out, too many points,
// oversized files and control characters, each refused in one line naming the
// limit (the command line adds the option that raises it), or read where it is
// within limits.
#include <gtest/gtest.h>

#include <functional>
#include <optional>

#include "core/error.h"
#include "core/limits.h"
#include "core/safe_text.h"
#include "tests/support/errors.h"
#include "toolpath/svg_input.h"

namespace penrelief {
namespace {

constexpr const char* kHead =
    "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\" "
    "width=\"100mm\" height=\"100mm\" viewBox=\"0 0 100 100\">\n";

// The limit the last ErrorOf refusal said it passed, if it was a limit.
std::optional<Limit> lastLimit;

std::string ErrorOf(const std::function<void()>& f) {
  return test::ErrorOf(f, ErrorKind::Data, &lastLimit);
}

std::string Nested(int depth) {
  std::string s = kHead;
  for (int i = 0; i < depth; ++i) s += "<g>";
  s += "<line x1=\"1\" y1=\"1\" x2=\"2\" y2=\"2\"/>";
  for (int i = 0; i < depth; ++i) s += "</g>";
  return s + "</svg>\n";
}

TEST(SvgLimits, DeepNestingIsRefusedByTheDepthLimit) {
  std::string msg = ErrorOf([] { toolpath::ParseSvgDrawing(Nested(20000), "deep.svg"); });
  EXPECT_NE(msg.find("deep.svg:2: elements nest deeper than the limit of 256"), std::string::npos)
      << msg;
  EXPECT_EQ(lastLimit, Limit::Depth) << msg;
}

TEST(SvgLimits, DeepNestingWithinARaisedLimitIsReadWithoutRecursion) {
  // 50,000 levels overflowed the old recursive reader's stack.
  toolpath::SvgReadOptions o;
  o.limits.maxDepth = 60000;
  toolpath::Drawing d = toolpath::ParseSvgDrawing(Nested(50000), "deep.svg", o);
  ASSERT_EQ(d.lines.size(), 1u);
  EXPECT_EQ(d.pts[0], glm::dvec2(1, 1));
}

TEST(SvgLimits, BillionLaughsIsRefused) {
  std::string s = "<?xml version=\"1.0\"?>\n<!DOCTYPE svg [\n<!ENTITY a0 \"0123456789\">\n";
  for (int i = 1; i <= 10; ++i) {
    s += "<!ENTITY a" + std::to_string(i) + " \"";
    for (int k = 0; k < 10; ++k) s += "&a" + std::to_string(i - 1) + ";";
    s += "\">\n";
  }
  s += "]>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"1\" height=\"1\" id=\"&a10;\"/>\n";
  std::string msg = ErrorOf([&] { toolpath::ParseSvgDrawing(s, "lol.svg"); });
  EXPECT_NE(msg.find("lol.svg:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("entity expansion passes its limit of 1048576 bytes"), std::string::npos)
      << msg;
}

// A small file that fans out through <use>: each level uses the one below 4 times.
std::string FanOut(int levels) {
  std::string s = kHead;
  s += "<defs><path id=\"l0\" d=\"M 10 10 L 20 20\"/>\n";
  for (int i = 1; i <= levels; ++i) {
    s += "<g id=\"l" + std::to_string(i) + "\">";
    for (int k = 0; k < 4; ++k)
      s += "<use xlink:href=\"#l" + std::to_string(i - 1) + "\" x=\"" + std::to_string(k) + "\"/>";
    s += "</g>\n";
  }
  s += "</defs><use xlink:href=\"#l" + std::to_string(levels) + "\"/>\n</svg>\n";
  return s;
}

TEST(SvgLimits, UseFanOutIsCountedAgainstTheCopyLimit) {
  const std::string svg = FanOut(8);  // 4^8 = 65,536 copies of one line
  EXPECT_LT(svg.size(), 2000u);
  toolpath::Drawing d = toolpath::ParseSvgDrawing(svg, "fan.svg");
  EXPECT_EQ(d.lines.size(), 65536u);
  toolpath::SvgReadOptions o;
  o.limits.maxUseCopies = 10000;
  std::string msg = ErrorOf([&] { toolpath::ParseSvgDrawing(svg, "fan.svg", o); });
  EXPECT_NE(msg.find("<use> makes more than the limit of 10000 copies"), std::string::npos) << msg;
  EXPECT_EQ(lastLimit, Limit::UseCopies) << msg;
}

TEST(SvgLimits, PointsAreCountedWhileCurvesAreFlattened) {
  toolpath::SvgReadOptions o;
  o.limits.maxPoints = 1000;
  // One circle of radius 40 mm at 1e-5 mm tolerance needs far more than 1000 points.
  o.flattenToleranceMm = 1e-5;
  std::string svg = std::string(kHead) + "<circle cx=\"50\" cy=\"50\" r=\"40\"/></svg>";
  std::string msg = ErrorOf([&] { toolpath::ParseSvgDrawing(svg, "big.svg", o); });
  EXPECT_NE(msg.find("big.svg:2: the drawing passes the limit of 1000 points"), std::string::npos)
      << msg;
  EXPECT_EQ(lastLimit, Limit::Points) << msg;
  o.flattenToleranceMm = 0.5;
  EXPECT_EQ(toolpath::ParseSvgDrawing(svg, "big.svg", o).lines.size(), 1u);
}

TEST(SvgLimits, OversizedTextIsRefused) {
  toolpath::SvgReadOptions o;
  o.limits.maxInputBytes = 64;
  std::string msg = ErrorOf([&] { toolpath::ParseSvgDrawing(Nested(3), "huge.svg", o); });
  EXPECT_NE(msg.find("over the input limit of 64 bytes"), std::string::npos) << msg;
  EXPECT_EQ(lastLimit, Limit::InputBytes) << msg;
}

TEST(SvgLimits, QuotedInputIsEscapedAndCut) {
  std::string evil = "\x1b[2J\x1b]0;pwned\x07\nthick";
  evil += std::string(200, 'w');
  std::string svg = std::string(kHead) + "<line x2=\"1\" stroke-width=\"" + evil + "\"/></svg>";
  std::string msg = ErrorOf([&] { toolpath::ParseSvgDrawing(svg, "esc.svg"); });
  EXPECT_EQ(msg.find('\x1b'), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\x07'), std::string::npos) << msg;
  EXPECT_NE(msg.find("bad stroke-width \"\\x1b[2J\\x1b]0;pwned\\x07\\x0athick"), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("www\"..."), std::string::npos) << msg;
  EXPECT_LT(msg.size(), 160u) << msg;
  // Path data quoted at the error's place.
  std::string path = std::string(kHead) + "<path d=\"M 1 1 L \x1b[31m\"/></svg>";
  msg = ErrorOf([&] { toolpath::ParseSvgDrawing(path, "esc.svg"); });
  EXPECT_EQ(msg.find('\x1b'), std::string::npos) << msg;
  EXPECT_NE(msg.find("\\x1b[31m"), std::string::npos) << msg;
}

TEST(SvgLimits, TextOutsideTheRootIsRefusedAndABomIsRead) {
  std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"1\" height=\"1\"/>";
  std::string msg = ErrorOf([&] { toolpath::ParseSvgDrawing("junk\n" + svg, "j.svg"); });
  EXPECT_NE(msg.find("j.svg:1: text outside the root element"), std::string::npos) << msg;
  msg = ErrorOf([&] { toolpath::ParseSvgDrawing(svg + "\ntrailing", "j.svg"); });
  EXPECT_NE(msg.find("j.svg:"), std::string::npos) << msg;
  EXPECT_EQ(toolpath::ParseSvgDrawing("\xEF\xBB\xBF" + svg, "bom.svg").pageWidthMm, 25.4 / 96);
}

TEST(SafeText, QuoteEscapesControlsAndCutsAtSixtyCharacters) {
  EXPECT_EQ(Quote("plain"), "\"plain\"");
  EXPECT_EQ(Quote("a\x1b"
                  "b\n"),
            "\"a\\x1bb\\x0a\"");
  EXPECT_EQ(Quote("say \"hi\""), "\"say \\\"hi\\\"\"");
  EXPECT_EQ(Quote(std::string(100, 'x')), "\"" + std::string(60, 'x') + "\"...");
  // A cut never splits a UTF-8 sequence: 59 ASCII then a two-byte e-acute.
  std::string utf = std::string(59, 'x') + "\xc3\xa9" + "tail";
  EXPECT_EQ(Quote(utf), "\"" + std::string(59, 'x') + "\"...");
  EXPECT_EQ(EscapeControl("tab\there\x7f"), "tab\\x09here\\x7f");
}

}  // namespace
}  // namespace penrelief
