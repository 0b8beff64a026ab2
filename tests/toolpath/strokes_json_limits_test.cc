// The stroke dump reader on nlohmann-json: deep nesting refused by the depth
// limit (and read without recursion below it), damage named by stroke and
// point, quoted input escaped.
#include <gtest/gtest.h>

#include <functional>
#include <optional>

#include "core/error.h"
#include "core/limits.h"
#include "tests/support/errors.h"
#include "toolpath/strokes_json.h"

namespace penrelief {
namespace {

// The limit the last ErrorOf refusal said it passed, if it was a limit.
std::optional<Limit> lastLimit;

std::string ErrorOf(const std::function<void()>& f) {
  return test::ErrorOf(f, ErrorKind::Data, &lastLimit);
}

std::string Nested(int depth) {
  return "{\"page_mm\": [10, 10], \"extra\": " + std::string(static_cast<size_t>(depth), '[') +
         std::string(static_cast<size_t>(depth), ']') + "}";
}

TEST(StrokesJsonLimits, DeepNestingIsRefusedByTheDepthLimit) {
  std::string msg = ErrorOf([] { toolpath::ParseStrokesJson(Nested(140000), "deep.json"); });
  EXPECT_NE(msg.find("deep.json: arrays and objects nest deeper than the limit of 256"),
            std::string::npos)
      << msg;
  EXPECT_EQ(lastLimit, Limit::Depth) << msg;
}

TEST(StrokesJsonLimits, DeepNestingUnderARaisedLimitIsSkippedWithoutRecursion) {
  InputLimits limits;
  limits.maxDepth = 300000;
  toolpath::Drawing d = toolpath::ParseStrokesJson(Nested(200000), "deep.json", limits);
  EXPECT_EQ(d.pageWidthMm, 10);
  EXPECT_TRUE(d.lines.empty());
}

TEST(StrokesJsonLimits, DamageIsNamedByStrokeAndPoint) {
  struct Case {
    const char* text;
    const char* want;
  } cases[] = {
      {"{\"page_mm\": [1, 1], \"strokes\": [{\"points\": [[1, 2, 3]]}, {\"points\": [[1, 2, 3], "
       "[4, 5, -1]]}]}",
       "s.json: strokes[1].points[1]: a stroke width is negative"},
      {"{\"page_mm\": [1, 1], \"strokes\": [{\"points\": [[1, 2, 3, 4]]}]}",
       "strokes[0].points[0]: a point is [x, y, width]"},
      {"{\"page_mm\": [1, 1], \"strokes\": [{\"points\": [[1, \"2\", 3]]}]}",
       "strokes[0].points[0]: a string is not expected here"},
      {"{\"page_mm\": [0, 1]}", "s.json: page_mm: must be two positive sizes"},
      {"{\"page_mm\": \"A4\"}", "a string is not expected here"},
      {"{\"strokes\": []}", "no page_mm: not a penrelief stroke dump"},
      {"[1, 2]", "s.json: the document: an array is not expected here"},
      {"{\"page_mm\": [1, 1],\n\n \"strokes\": [}", "s.json:3: not valid JSON"},
      {"{\"page_mm\": [1, 1], \"width_unit\": \"in\"}",
       "width_unit: is \"in\", not \"pt\" or \"mm\""},
  };
  for (const Case& c : cases) {
    std::string msg = ErrorOf([&] { toolpath::ParseStrokesJson(c.text, "s.json"); });
    EXPECT_NE(msg.find(c.want), std::string::npos) << "got: " << msg << "\nwant: " << c.want;
  }
}

TEST(StrokesJsonLimits, QuotedInputIsEscaped) {
  std::string msg = ErrorOf([] {
    toolpath::ParseStrokesJson("{\"page_mm\": [1, 1], \"width_unit\": \"\\u001b[31mred\\nline\"}",
                               "e.json");
  });
  EXPECT_EQ(msg.find('\x1b'), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  EXPECT_NE(msg.find("\"\\x1b[31mred\\x0aline\""), std::string::npos) << msg;
}

TEST(StrokesJsonLimits, PointsPastTheLimitAreRefused) {
  InputLimits limits;
  limits.maxPoints = 3;
  std::string msg = ErrorOf([&] {
    toolpath::ParseStrokesJson(
        "{\"page_mm\": [1, 1], \"strokes\": [{\"points\": [[1, 2, 3], [1, 3, 3]]}, {\"points\": "
        "[[1, 2, 3], [1, 3, 3]]}]}",
        "p.json", limits);
  });
  EXPECT_NE(msg.find("strokes[1]: the drawing passes the limit of 3 points"), std::string::npos)
      << msg;
  EXPECT_EQ(lastLimit, Limit::Points) << msg;
}

TEST(StrokesJsonLimits, ReadsKnownKeysAndSkipsTheRest) {
  toolpath::Drawing d = toolpath::ParseStrokesJson(
      "{\"page_mm\": [100, 50], \"width_unit\": \"mm\", \"extra\": {\"a\": [1, {\"b\": null}]}, "
      "\"strokes\": [{\"class\": \"silhouettes\", \"unknown\": true, \"points\": [[1, 2, 0.5], "
      "[3, 4, 0.25]]}, {\"points\": [[9, 9, 1]]}, {\"class\": \"form-lines\", \"points\": [[5, 6, "
      "1], [7, 8, 1], [9, 9, 1]]}]}",
      "r.json");
  ASSERT_EQ(d.lines.size(), 2u);
  EXPECT_EQ(d.layers, (std::vector<std::string>{"silhouettes", "strokes", "form-lines"}));
  EXPECT_EQ(d.lines[0].layer, 0);
  EXPECT_EQ(d.lines[1].layer, 2);
  EXPECT_EQ(d.pts[1], glm::dvec2(3, 4));
  EXPECT_EQ(d.widthMm[1], 0.25f);
  EXPECT_EQ(d.lines[1].count, 3u);
}

}  // namespace
}  // namespace penrelief
