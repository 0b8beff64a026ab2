// Several pens: the profile's [[pens]], each layer's pen, the per-pen
// toolpath and its G-code (park, lift, M0, the pen line), and a one-pen
// profile's job byte for byte as before pens existed.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/color.h"
#include "core/error.h"
#include "drivers/gcode_job.h"
#include "machine/estimate.h"
#include "machine/gcode_header.h"
#include "machine/profile.h"
#include "tests/support/drawings.h"
#include "tests/support/test_util.h"
#include "toolpath/svg_input.h"
#include "toolpath/toolpath.h"

namespace penrelief {
namespace {

// A two-pen profile over the A4 machine: "black" and a blue with its own feed and dwell.
std::string TwoPens(const std::string& extra = "") {
  return "extends = \"" PENRELIEF_SOURCE_DIR
         "/machines/grbl_servo_a4.toml\"\n"
         "name = \"two pens\"\n"
         "[[pens]]\nname = \"black\"\nwidth_mm = 0.3\n"
         "[[pens]]\nname = \"blue\"\nwidth_mm = 0.5\ncolor = \"#1f5fbf\"\n"
         "draw_feed_mm_min = 1200\ndown_dwell_ms = 250\n"
         "[pen_change]\npark_mm = [20, 30]\nseconds = 45\n"
         "[page]\nfit = \"none\"\n" +
         extra;
}

machine::MachineProfile Load(const test::ScratchDir& dir, const std::string& text) {
  return machine::LoadMachine(dir.Write("pens.toml", text));
}

// Layer "a" (three horizontal strokes) and layer "b" (three vertical ones, one
// wider than the blue pen: two passes).
toolpath::Drawing TwoLayers() {
  toolpath::Drawing d = test::BlankPage(150, 100, {"a", "b"});
  for (int k = 0; k < 3; ++k) {
    d.Add(0, {{10.0, 20.0 + 20 * k}, {60.0, 20.0 + 20 * k}}, 0.3f);
    d.Add(1, {{80.0 + 20 * k, 10.0}, {80.0 + 20 * k, 90.0}}, k == 2 ? 0.9f : 0.5f);
  }
  return d;
}

std::string WithoutPauses(const std::string& gcode) {
  std::string out;
  for (size_t pos = 0; pos < gcode.size();) {
    size_t nl = gcode.find('\n', pos);
    const std::string line = gcode.substr(pos, nl - pos + 1);
    if (line != "M0\n") out += line;
    pos = nl + 1;
  }
  return out;
}

TEST(Pens, OnePenProfileGivesTodaysJobByteForByte) {
  const machine::MachineProfile m = machine::LoadMachine(machine::DefaultMachinePath());
  EXPECT_FALSE(m.namedPens);
  ASSERT_EQ(m.pens.size(), 1u);
  const toolpath::Drawing d =
      toolpath::ReadSvgDrawing(PENRELIEF_SOURCE_DIR "/tests/golden/pens_single.svg");
  const std::vector<int> layerPen = toolpath::PensForLayers(d, m, {});
  EXPECT_EQ(layerPen, std::vector<int>(d.layers.size(), 0));
  const toolpath::ToolpathResult r = toolpath::BuildPenPlan(d, m, {}, true, layerPen);
  ASSERT_TRUE(r.stats.improveConverged);
  EXPECT_EQ(r.gcode, ReadFile(PENRELIEF_SOURCE_DIR "/tests/golden/pens_single_a4.gcode"));
  EXPECT_EQ(r.stats.penChanges, 0);
  EXPECT_EQ(r.gcode.find("M0"), std::string::npos);
  EXPECT_EQ(r.gcode.find("; penrelief pen"), std::string::npos);
}

TEST(Pens, TwoPenJobChangesPensOnceParkedLiftedAndPaused) {
  test::ScratchDir dir;
  const machine::MachineProfile m = Load(dir, TwoPens());
  ASSERT_TRUE(m.namedPens);
  ASSERT_EQ(m.pens.size(), 2u);
  const toolpath::Drawing d = TwoLayers();
  const std::vector<int> layerPen = toolpath::PensForLayers(d, m, {{"a", "black"}, {"b", "blue"}});
  ASSERT_EQ(layerPen, (std::vector<int>{0, 1}));
  toolpath::ToolpathParams params;
  params.penOrder = {"black", "blue"};
  const toolpath::ToolpathResult r = toolpath::BuildPenPlan(d, m, params, false, layerPen);
  ASSERT_EQ(r.plan.parts.size(), 2u);
  EXPECT_EQ(r.stats.penChanges, 1);
  EXPECT_EQ(r.plan.parts[0].pen, 0);
  EXPECT_EQ(r.plan.parts[1].pen, 1);
  EXPECT_EQ(r.stats.pens[1].passes, 4);  // two strokes of one pass, one of two

  const drivers::GcodeJob job = drivers::ParseJob(r.gcode, "two.gcode", m);
  ASSERT_EQ(job.parts.size(), 2u);
  EXPECT_EQ(job.parts[0].pen.pen.name, "black");
  EXPECT_EQ(job.parts[1].pen.pen.name, "blue");
  EXPECT_EQ(job.parts[1].pen.pen.color, (Rgb{0x1f, 0x5f, 0xbf}));
  EXPECT_DOUBLE_EQ(job.parts[1].pen.pen.widthMm, 0.5);
  int pauses = 0;
  for (size_t i = 0; i < job.lines.size(); ++i) {
    const drivers::JobLine& l = job.lines[i];
    if (!l.pause) continue;
    ++pauses;
    // Parked and lifted before the pause, and in the blue pen's part.
    const drivers::JobState before = drivers::StateBefore(job, static_cast<int64_t>(i));
    EXPECT_FALSE(before.penDown);
    EXPECT_NEAR(before.x, 20.0, 1e-9);
    EXPECT_NEAR(before.y, 30.0, 1e-9);
    EXPECT_EQ(job.lines[i - 1].text, "G0X20.000Y30.000");
    EXPECT_EQ(l.part, 1);
    EXPECT_EQ(static_cast<int64_t>(i), job.parts[1].firstLine);
  }
  EXPECT_EQ(pauses, 1);
  // Each part draws its own layer's strokes, the blue at its own feed and dwell.
  double drawn[2] = {0, 0};
  bool blueFeed = false, blueDwell = false;
  for (const drivers::JobLine& l : job.lines) {
    if (l.penDownMm > 0) drawn[l.part] += l.penDownMm;
    if (l.part == 1 && l.text.find("F1200") != std::string::npos) blueFeed = true;
    if (l.part == 1 && l.text == "G4P0.250") blueDwell = true;
    if (l.part == 0) {
      EXPECT_EQ(l.text.find("F1200"), std::string::npos) << l.text;
    }
  }
  EXPECT_NEAR(drawn[0], 150.0, 1e-6);
  EXPECT_NEAR(drawn[1], 4 * 80.0, 0.5);  // and the step between the wide stroke's two passes
  EXPECT_TRUE(blueFeed);
  EXPECT_TRUE(blueDwell);
  // The estimate counts the change at the profile's 45 s (and the stop M0
  // makes before it, which the park move alone would not: a few ms).
  const double with = machine::EstimatePlotSeconds(r.gcode, m);
  const double without = machine::EstimatePlotSeconds(WithoutPauses(r.gcode), m);
  EXPECT_NEAR(with - without, 45.0, 0.05);
  EXPECT_NEAR(r.stats.final.plotSeconds, with, 1e-9);
  EXPECT_NEAR(r.stats.pens[0].plotSeconds + r.stats.pens[1].plotSeconds, with, 1e-6);
  EXPECT_GT(r.stats.pens[1].plotSeconds, 45.0);
}

TEST(Pens, PensDrawLightToDarkUnlessTheOrderIsStated) {
  test::ScratchDir dir;
  const machine::MachineProfile m =
      Load(dir, TwoPens("[[pens]]\nname = \"fine\"\nwidth_mm = 0.1\n"
                        "[[pens]]\nname = \"yellow\"\nwidth_mm = 0.3\ncolor = \"gold\"\n"));
  ASSERT_EQ(m.pens.size(), 4u);
  // Yellow is lightest, blue next; the two blacks finer first.
  EXPECT_EQ(machine::PenOrder(m, {0, 1, 2, 3}, {}), (std::vector<int>{3, 1, 2, 0}));
  EXPECT_EQ(machine::PenOrder(m, {0, 1, 2, 3}, {"black"}), (std::vector<int>{0, 3, 1, 2}));
  EXPECT_EQ(machine::PenOrder(m, {0, 2}, {"blue", "black"}), (std::vector<int>{0, 2}));
  try {
    machine::PenOrder(m, {0}, {"red"});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'red'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'black', 'blue', 'fine' and 'yellow'"), std::string::npos)
        << e.what();
  }
}

TEST(Pens, ALayerMappedToAPenTheProfileLacksNamesThePensItHas) {
  test::ScratchDir dir;
  const machine::MachineProfile m = Load(dir, TwoPens());
  try {
    toolpath::PensForLayers(TwoLayers(), m, {{"b", "green"}});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Usage);
    const std::string what = e.what();
    EXPECT_NE(what.find("layer 'b'"), std::string::npos) << what;
    EXPECT_NE(what.find("'green'"), std::string::npos) << what;
    EXPECT_NE(what.find("'black' and 'blue'"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  // A layer labelled as penrelief labels a pen's layer ("2 blue") goes to that pen.
  toolpath::Drawing d = TwoLayers();
  d.layers = {"1 black", "2 blue"};
  EXPECT_EQ(toolpath::PensForLayers(d, m, {}), (std::vector<int>{0, 1}));
}

TEST(Pens, BadProfilesGetOneLineErrorsNamingTheKey) {
  test::ScratchDir dir;
  struct Case {
    std::string text, key, words;
  };
  const std::vector<Case> cases = {
      {TwoPens("[[pens]]\nname = \"blue\"\nwidth_mm = 0.4\n"), "pens[2].name",
       "is the name of pens[1] already"},
      {TwoPens("[[pens]]\nname = \"teal2\"\nwidth_mm = 0.4\ncolor = \"#12345\"\n"), "pens[2].color",
       "is not a CSS colour"},
      {TwoPens("[[pens]]\nname = \"sky\"\nwidth_mm = 0.4\ncolor = \"bleu\"\n"), "pens[2].color",
       "\"bleu\" is not a CSS colour"},
      {TwoPens("[[pens]]\nname = \"two words\"\nwidth_mm = 0.4\n"), "pens[2].name",
       "letters, digits"},
      {TwoPens("[[pens]]\nname = \"thin\"\n"), "pens[2].width_mm", "missing required key"},
      {TwoPens("[pen]\nwidth_mm = 0.3\n"), "pen.width_mm", "conflicts with [[pens]]"},
      {TwoPens().replace(TwoPens().find("[20, 30]"), 8, "[500, 30]"), "pen_change.park_mm",
       "outside the drawable area"},
      {TwoPens("[[pens]]\nname = \"p\"\nwidth_mm = 0.3\nwidht = 2\n"), "pens[2].widht",
       "unknown key"},
  };
  for (const Case& c : cases) {
    try {
      Load(dir, c.text);
      ADD_FAILURE() << "accepted: " << c.key;
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.kind(), ErrorKind::Usage) << what;
      EXPECT_NE(what.find(c.key), std::string::npos) << what;
      EXPECT_NE(what.find(c.words), std::string::npos) << what;
      EXPECT_NE(what.find("pens.toml:"), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
  std::string nine = TwoPens();
  for (int k = 0; k < 7; ++k)
    nine += "[[pens]]\nname = \"p" + std::to_string(k) + "\"\nwidth_mm = 0.3\n";
  EXPECT_THROW(Load(dir, nine), Error);
}

TEST(Pens, APenLineReadsBackAsThePen) {
  machine::Pen p;
  p.name = "blue";
  p.widthMm = 0.3;
  p.color = {0x1f, 0x5f, 0xbf};
  const std::string line = machine::PenLine(p, 2, 3);
  EXPECT_EQ(line, "; penrelief pen 3/3 'blue' 0.3 mm #1f5fbf\n");
  std::optional<machine::JobPen> back = machine::ParsePenLine(line.substr(0, line.size() - 1));
  ASSERT_TRUE(back);
  EXPECT_EQ(back->pen.name, "blue");
  EXPECT_EQ(back->pen.widthMm, 0.3);
  EXPECT_EQ(back->pen.color, p.color);
  EXPECT_EQ(back->index, 2);
  EXPECT_EQ(back->count, 3);
  EXPECT_FALSE(machine::ParsePenLine("; penrelief pen 4/3 'blue' 0.3 mm #1f5fbf"));
  EXPECT_FALSE(machine::ParsePenLine("; penrelief pen 1/3 'blue' 0.3 mm bleu"));
  EXPECT_FALSE(machine::ParsePenLine("; penrelief toolpath for x"));
  // GRBL ignores the line: nothing but a comment, no real-time characters.
  EXPECT_EQ(line.find_first_of("?!~()"), std::string::npos);
}

TEST(Pens, CssColoursParse) {
  EXPECT_EQ(ParseCssColor("navy"), (Rgb{0, 0, 128}));
  EXPECT_EQ(ParseCssColor(" RebeccaPurple "), (Rgb{0x66, 0x33, 0x99}));
  EXPECT_EQ(ParseCssColor("#1F5FBF"), (Rgb{0x1f, 0x5f, 0xbf}));
  EXPECT_EQ(ParseCssColor("#abc"), (Rgb{0xaa, 0xbb, 0xcc}));
  EXPECT_EQ(ParseCssColor("rgb(31, 95, 191)"), (Rgb{31, 95, 191}));
  EXPECT_EQ(ParseCssColor("rgb(100% 0% 50%)"), (Rgb{255, 0, 128}));
  for (const char* bad : {"", "#12345", "#ggg", "bleu", "rgb(1, 2)", "rgb(300, 0, 0)",
                          "rgb(10%, 0, 0)", "rgb(-1, 0, 0)"})
    EXPECT_FALSE(ParseCssColor(bad)) << bad;
  EXPECT_EQ(HexColor({0x1f, 0x5f, 0xbf}), "#1f5fbf");
  EXPECT_NEAR(Luminance({255, 255, 255}), 1.0, 1e-12);
  EXPECT_EQ(Luminance({0, 0, 0}), 0.0);
}

}  // namespace
}  // namespace penrelief
