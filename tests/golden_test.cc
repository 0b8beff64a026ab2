// Golden drawing: Figure 13 at 320 x 200 px, compared as geometry with stated
// tolerances. Regenerate with PENRELIEF_UPDATE_GOLDENS=1 (see tests/golden/README.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/atomic_file.h"
#include "core/png_io.h"
#include "render/lines/stroke_io.h"
#include "render/scene/pipeline.h"
#include "tests/support/drawing_compare.h"
#include "tests/support/test_util.h"
#include "toolpath/svg_input.h"

namespace penrelief {
namespace {

TEST(Golden, Figure13SmallMatchesTheGoldenGeometry) {
  scene::Scene scene = test::SmallFig13();
  scene::DrawingJob job = scene::BuildDrawingJob(scene);
  std::string actual = lines::EncodeSvg(job.drawing.visible, {});
  std::string goldenPath = test::SourcePath("tests/golden/fig13_320x200.svg");
  const char* update = std::getenv("PENRELIEF_UPDATE_GOLDENS");
  if (update && std::string(update) == "1") {
    WriteFileAtomic(goldenPath, actual);
    GTEST_SKIP() << "golden rewritten: " << goldenPath;
  }
  ASSERT_TRUE(test::FileExists(goldenPath))
      << "missing golden; run with PENRELIEF_UPDATE_GOLDENS=1";
  std::string expected = ReadFile(goldenPath);
  if (actual == expected) return;  // same bytes: nothing more to compare

  const toolpath::Drawing a = toolpath::ParseSvgDrawing(actual, "the drawing"),
                          e = toolpath::ParseSvgDrawing(expected, goldenPath);
  bool ok = true;
  for (const char* layer : {"form-lines", "silhouettes"}) {
    double la = test::LayerLengthMm(a, layer), le = test::LayerLengthMm(e, layer);
    EXPECT_NEAR(la, le, test::kLengthTolerance * le) << layer << " length, mm";
    ok &= std::abs(la - le) <= test::kLengthTolerance * le;
    double ia = test::LayerInkMm2(a, layer), ie = test::LayerInkMm2(e, layer);
    EXPECT_NEAR(ia, ie, test::kLengthTolerance * ie) << layer << " ink (length x width), mm^2";
    ok &= std::abs(ia - ie) <= test::kLengthTolerance * ie;
  }
  std::vector<glm::dvec2> sa = test::DrawingSamples(a), se = test::DrawingSamples(e);
  double ae = test::MatchedShare(sa, se), ea = test::MatchedShare(se, sa);
  EXPECT_GE(ae, test::kMatchedShare) << "share of the drawing near the golden";
  EXPECT_GE(ea, test::kMatchedShare) << "share of the golden near the drawing";
  ok &= ae >= test::kMatchedShare && ea >= test::kMatchedShare;
  if (!ok) {
    // Leave the evidence next to the test binary (in the build folder).
    std::string dir =
        std::filesystem::read_symlink("/proc/self/exe").parent_path().string() + "/golden_report";
    std::filesystem::create_directories(dir);
    WriteFileAtomic(dir + "/fig13_actual.svg", actual);
    WriteFileAtomic(dir + "/fig13_actual.png",
                    EncodePng(lines::RasterizePreview(job.drawing.visible, job.mesh.camera)));
    ADD_FAILURE() << "report written to " << dir;
  }
}

TEST(DrawingCompare, ADrawingMatchesItselfAndNotItsCopyMovedAMillimetre) {
  // Lines 2 mm apart: moved by 1 mm, each lies 1 mm from the nearest other.
  auto lines = [](double dy) {
    toolpath::Drawing d;
    d.layers = {"form-lines"};
    for (int y = 10; y < 60; y += 2) d.Add(0, {{10.0, y + dy}, {60.0, y + dy + 5.0}}, 0.3f);
    return d;
  };
  const toolpath::Drawing a = lines(0.0), moved = lines(1.0);
  const std::vector<glm::dvec2> sa = test::DrawingSamples(a), sm = test::DrawingSamples(moved);
  EXPECT_GT(sa.size(), 25u * 500u);  // 50.25 mm a line at 0.1 mm
  EXPECT_EQ(test::MatchedShare(sa, sa), 1.0);
  EXPECT_LT(test::MatchedShare(sa, sm), 0.1);
  EXPECT_LT(test::MatchedShare(sm, sa), 0.1);
  EXPECT_NEAR(test::LayerLengthMm(a, "form-lines"), 25 * std::hypot(50.0, 5.0), 1e-9);
  EXPECT_NEAR(test::LayerInkMm2(a, "form-lines"), double{0.3f} * 25 * std::hypot(50.0, 5.0), 1e-9);
  EXPECT_EQ(test::LayerLengthMm(a, "silhouettes"), 0.0);
}

}  // namespace
}  // namespace penrelief
