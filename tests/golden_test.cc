// Golden drawing: Figure 13 at 320 x 200 px, compared as geometry with stated
// tolerances. Regenerate with PENRELIEF_UPDATE_GOLDENS=1 (see tests/golden/README.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include "core/atomic_file.h"
#include "core/png_io.h"
#include "render/lines/stroke_io.h"
#include "render/scene/pipeline.h"
#include "tests/support/svg_reader.h"
#include "tests/support/test_util.h"

namespace penrelief {
namespace {

constexpr double kSampleMm = 0.1;       // polylines are compared at points this far apart
constexpr double kNearMm = 0.25;        // a sample matches when the other drawing passes this close
constexpr double kMatchedShare = 0.98;  // of samples, each way
constexpr double kLengthTolerance = 0.02;  // relative, per layer

std::vector<glm::dvec2> Samples(const test::SvgDrawing& svg) {
  std::vector<glm::dvec2> out;
  for (const auto& line : svg.lines)
    for (size_t i = 1; i < line.points.size(); ++i) {
      glm::dvec2 a = line.points[i - 1], b = line.points[i];
      int n = std::max(1, static_cast<int>(std::ceil(glm::length(b - a) / kSampleMm)));
      for (int k = 0; k < n; ++k) out.push_back(a + (b - a) * (static_cast<double>(k) / n));
    }
  return out;
}

// Share of `from` within kNearMm of some point of `to` (grid buckets of kNearMm).
// Ink per layer: length times stroke width, mm^2 (checks the width grading).
double LayerInk(const test::SvgDrawing& svg, const std::string& layer) {
  double ink = 0;
  for (const auto& line : svg.lines)
    if (line.layer == layer)
      for (size_t i = 1; i < line.points.size(); ++i)
        ink += glm::length(line.points[i] - line.points[i - 1]) * line.widthMm;
  return ink;
}

double MatchedShare(const std::vector<glm::dvec2>& from, const std::vector<glm::dvec2>& to) {
  auto cell = [](glm::dvec2 p) {
    return (static_cast<int64_t>(std::floor(p.x / kNearMm)) << 32) ^
           static_cast<int64_t>(static_cast<uint32_t>(std::floor(p.y / kNearMm)));
  };
  std::unordered_map<int64_t, std::vector<glm::dvec2>> grid;
  for (glm::dvec2 p : to) grid[cell(p)].push_back(p);
  size_t matched = 0;
  for (glm::dvec2 p : from) {
    bool hit = false;
    for (int dx = -1; dx <= 1 && !hit; ++dx)
      for (int dy = -1; dy <= 1 && !hit; ++dy) {
        auto it = grid.find(cell(p + glm::dvec2(dx, dy) * kNearMm));
        if (it == grid.end()) continue;
        for (glm::dvec2 q : it->second)
          if (glm::length(p - q) <= kNearMm) {
            hit = true;
            break;
          }
      }
    matched += hit;
  }
  return from.empty() ? 1.0 : static_cast<double>(matched) / static_cast<double>(from.size());
}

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

  test::SvgDrawing a = test::ParseSvg(actual), e = test::ParseSvg(expected);
  bool ok = true;
  for (const char* layer : {"form-lines", "silhouettes"}) {
    double la = test::LayerLengthMm(a, layer), le = test::LayerLengthMm(e, layer);
    EXPECT_NEAR(la, le, kLengthTolerance * le) << layer << " length, mm";
    ok &= std::abs(la - le) <= kLengthTolerance * le;
    double ia = LayerInk(a, layer), ie = LayerInk(e, layer);
    EXPECT_NEAR(ia, ie, kLengthTolerance * ie) << layer << " ink (length x width), mm^2";
    ok &= std::abs(ia - ie) <= kLengthTolerance * ie;
  }
  std::vector<glm::dvec2> sa = Samples(a), se = Samples(e);
  double ae = MatchedShare(sa, se), ea = MatchedShare(se, sa);
  EXPECT_GE(ae, kMatchedShare) << "share of the drawing near the golden";
  EXPECT_GE(ea, kMatchedShare) << "share of the golden near the drawing";
  ok &= ae >= kMatchedShare && ea >= kMatchedShare;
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

}  // namespace
}  // namespace penrelief
