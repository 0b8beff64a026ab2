// Skeletal lines on analytic surfaces: a V-shaped valley gives one valley
// line on its thalweg and no ridge line, a ridge the reverse, a tilted plane
// none below its column's area; flow conserves area and drains a pit; the
// lines reach the SVG in their own layer, masked like the others.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "render/lines/fall_lines.h"
#include "render/lines/hachure_stage.h"
#include "render/lines/skeleton.h"
#include "render/lines/stroke_io.h"
#include "render/scene/pipeline.h"
#include "render/scene/scene.h"
#include "tests/support/terrain_fixtures.h"
#include "tests/support/test_util.h"

namespace penrelief {
namespace {

// 1200 m square, control nodes 20 m apart; samples about 10 m apart.
constexpr int kNodes = 61;
constexpr double kSpacing = 20.0;
constexpr double kThalweg = 603.0;  // nearer one sample column than the next

lines::SkeletonParams Params(double minArea) {
  lines::SkeletonParams p;
  p.enabled = true;
  p.minAreaM2 = minArea;
  p.samplesPerSpan = 2;
  return p;
}

struct Lines {
  std::vector<std::vector<glm::dvec3>> valleys, ridges;
};

// The skeleton's lines, valleys and ridges apart (valleys are traced first).
Lines Skeleton(const terrain::BSplineSurface& s, const lines::SkeletonParams& p) {
  lines::StrokeSet set;
  lines::SkeletonStats st;
  lines::ExtractSkeleton(s, p, {}, set, &st);
  Lines out;
  for (size_t k = 0; k < set.strokes.size(); ++k) {
    const lines::StrokeSet::Stroke& line = set.strokes[k];
    EXPECT_EQ(line.cls, lines::StrokeClass::Skeleton);
    std::vector<glm::dvec3> pts(set.world.begin() + line.first,
                                set.world.begin() + line.first + line.count);
    (k < st.valleyLines ? out.valleys : out.ridges).push_back(pts);
  }
  EXPECT_EQ(out.valleys.size() + out.ridges.size(), set.strokes.size());
  return out;
}

double SampleStep(const terrain::BSplineSurface& s) {
  glm::dvec3 a = s.Position(10.0, 10.0), b = s.Position(10.5, 10.0);
  return b.x - a.x;
}

TEST(Skeleton, VValleyGivesOneValleyLineOnTheThalwegAndNoRidgeLine) {
  auto vee = [](double x, double y) { return 0.2 * std::abs(x - kThalweg) + 0.05 * y; };
  terrain::BSplineSurface s = test::SurfaceOf(kNodes, kNodes, kSpacing, vee);
  Lines l = Skeleton(s, Params(3e4));
  ASSERT_EQ(l.valleys.size(), 1u);
  EXPECT_TRUE(l.ridges.empty());
  const double tol = 0.75 * SampleStep(s);
  double yMin = 1e9, yMax = -1e9;
  for (const glm::dvec3& p : l.valleys[0]) {
    EXPECT_NEAR(p.x, kThalweg, tol) << "at y " << p.y;
    // On the exact surface.
    std::optional<glm::dvec2> uv = lines::FastParamsAtXY(s, {p.x, p.y});
    ASSERT_TRUE(uv);
    EXPECT_NEAR(p.z, s.Position(uv->x, uv->y).z, 1e-6);
    yMin = std::min(yMin, p.y);
    yMax = std::max(yMax, p.y);
  }
  // From where 2 ha have gathered (a few rows below the top) to the outlet.
  EXPECT_LT(yMin, 15.0);
  EXPECT_GT(yMax, 1000.0);
  // Downstream: the line runs down the valley, widening as area gathers
  // (from minWidthPt at the threshold to maxWidthPt at 100 times it).
  EXPECT_GT(l.valleys[0].front().z, l.valleys[0].back().z);
  lines::StrokeSet set;
  lines::SkeletonParams p = Params(3e4);
  lines::ExtractSkeleton(s, p, {}, set);
  ASSERT_EQ(set.strokes.size(), 1u);
  for (size_t i = 1; i < set.widthPt.size(); ++i) EXPECT_GE(set.widthPt[i], set.widthPt[i - 1]);
  EXPECT_NEAR(set.widthPt.front(), p.minWidthPt, 0.1 * (p.maxWidthPt - p.minWidthPt));
  // At the outlet about 120 rows of 1.2 ha have gathered, 48 thresholds: log 48 / log 100.
  const double g = std::log(1200.0 * 1200.0 / 3e4) / std::log(100.0);
  EXPECT_NEAR(set.widthPt.back(), p.minWidthPt + g * (p.maxWidthPt - p.minWidthPt), 0.05);
}

TEST(Skeleton, RidgeGivesOneRidgeLineOnItsCrestAndNoValleyLine) {
  auto ridge = [](double x, double y) { return -0.2 * std::abs(x - kThalweg) + 0.05 * y; };
  terrain::BSplineSurface s = test::SurfaceOf(kNodes, kNodes, kSpacing, ridge);
  Lines l = Skeleton(s, Params(3e4));
  EXPECT_TRUE(l.valleys.empty());
  ASSERT_EQ(l.ridges.size(), 1u);
  for (const glm::dvec3& p : l.ridges[0]) EXPECT_NEAR(p.x, kThalweg, 0.75 * SampleStep(s));
  lines::SkeletonParams noRidges = Params(3e4);
  noRidges.ridges = false;
  EXPECT_TRUE(Skeleton(s, noRidges).ridges.empty());
}

TEST(Skeleton, TiltedPlaneGathersOneColumnAndDrawsNothingBelowThat) {
  auto plane = [](double x, double y) { return 0.01 * x + 0.05 * y; };
  terrain::BSplineSurface s = test::SurfaceOf(kNodes, kNodes, kSpacing, plane);
  lines::FlowGrid f = lines::RouteFlow(s, 2, 1, {});
  // Water runs straight down the columns: the most any sample gathers is
  // one column of samples, 1200 m by one sample step, or two where the
  // clamped grid's closer samples at its sides turn D8 diagonal.
  double most = 0;
  for (double a : f.areaM2) most = std::max(most, a);
  const double column = 1200.0 * SampleStep(s);
  EXPECT_GE(most, 0.95 * column);
  EXPECT_LE(most, 2.05 * column);
  Lines l = Skeleton(s, Params(3e4));
  EXPECT_TRUE(l.valleys.empty());
  EXPECT_TRUE(l.ridges.empty());
  // Not vacuous: with a threshold below a column's area, columns become lines.
  EXPECT_GT(Skeleton(s, Params(5e3)).valleys.size(), 20u);
}

TEST(Skeleton, FlowConservesAreaAndDrainsAPitToTheEdge) {
  auto pitted = [](double x, double y) {
    return 0.05 * y - 40.0 * std::exp(-((x - 500) * (x - 500) + (y - 700) * (y - 700)) / 2e4);
  };
  terrain::BSplineSurface s = test::SurfaceOf(kNodes, kNodes, kSpacing, pitted);
  for (int sign : {1, -1}) {
    lines::FlowGrid f = lines::RouteFlow(s, 2, sign, {});
    double atOutlets = 0;
    size_t outlets = 0;
    for (size_t q = 0; q < f.receiver.size(); ++q) {
      if (f.receiver[q] != lines::FlowGrid::kNoReceiver) continue;
      atOutlets += f.areaM2[q];
      ++outlets;
      int i = static_cast<int>(q % f.nx), j = static_cast<int>(q / f.nx);
      EXPECT_TRUE(i == 0 || j == 0 || i == f.nx - 1 || j == f.ny - 1)
          << "water stops inside at " << i << ", " << j;
    }
    EXPECT_EQ(outlets, static_cast<size_t>(2 * (f.nx + f.ny) - 4));
    EXPECT_NEAR(atOutlets, 1200.0 * 1200.0, 1e-6 * 1200.0 * 1200.0);
    // Every path ends at an outlet within as many steps as there are samples.
    for (size_t q = 0; q < f.receiver.size(); q += 37) {
      size_t steps = 0;
      for (uint32_t at = static_cast<uint32_t>(q); f.receiver[at] != lines::FlowGrid::kNoReceiver;
           at = f.receiver[at])
        ASSERT_LT(++steps, f.receiver.size());
    }
  }
  // The pit fills and spills: a valley line leaves it downhill.
  Lines l = Skeleton(s, Params(3e4));
  ASSERT_FALSE(l.valleys.empty());
}

TEST(Skeleton, LinesReachTheirOwnSvgLayerMaskedLikeTheOthers) {
  // The valley seen from its mouth, behind a hill standing in it.
  auto scene = [](double x, double y) {
    return 0.2 * std::abs(x - kThalweg) + 0.05 * y +
           80.0 * std::exp(-((x - kThalweg) * (x - kThalweg) + (y - 250) * (y - 250)) / 5e3);
  };
  terrain::BSplineSurface s = test::SurfaceOf(kNodes, kNodes, kSpacing, scene);
  const terrain::ViewParams v = test::PageView({kThalweg, -400, 200}, 0, -10, 50);
  terrain::Camera cam(v, {0, 0});
  lines::HachureParams h;
  h.method = lines::DrawMethod::Hachures;
  h.minTone = 1.0;  // skeleton and silhouettes only
  h.skeleton = Params(3e4);
  mesh::TessellationParams tp;
  mesh::SurfaceMesh mesh = mesh::Tessellate(s, cam, tp);
  lines::StrokeDrawing d = lines::DrawHachureStrokes(s, mesh, cam, {}, h, {});
  // Hidden when the ray from the eye (a pixel higher: the mask passes points
  // within one of its samples of an outline) meets the surface before it.
  auto hidden = [&](const glm::dvec3& p) { return test::HiddenByTerrain(s, cam, p, 1.5, 15, 1); };
  size_t candidatesHidden = 0, visible = 0, beyond = 0, seenHidden = 0;
  for (const auto& st : d.candidates.strokes)
    if (st.cls == lines::StrokeClass::Skeleton)
      for (uint32_t i = st.first; i < st.first + st.count; ++i)
        candidatesHidden += hidden(d.candidates.world[i]);
  for (const auto& st : d.visible.strokes) {
    if (st.cls != lines::StrokeClass::Skeleton) continue;
    for (uint32_t i = st.first; i < st.first + st.count; ++i) {
      const glm::dvec3& p = d.visible.world[i];
      seenHidden += hidden(p);
      ++visible;
      beyond += p.y > 400;
    }
  }
  // The mask passes points within one of its samples of an outline, where
  // the pieces' clipped ends lie: at most 1% of the visible points.
  EXPECT_LE(seenHidden, visible / 100);
  EXPECT_GT(candidatesHidden, 10u) << "the hill hides part of the valley line";
  EXPECT_GT(visible, 50u);
  EXPECT_GT(beyond, 20u) << "the valley shows again beyond the hill";
  std::string svg = lines::EncodeSvg(d.visible, {});
  size_t layer = svg.find("id=\"layer-skeleton\"");
  ASSERT_NE(layer, std::string::npos);
  EXPECT_LT(svg.find("id=\"layer-form-lines\""), layer);
  EXPECT_GT(svg.find("id=\"layer-silhouettes\""), layer);
  // Drawings without skeletal lines keep their two layers.
  h.skeleton.enabled = false;
  EXPECT_EQ(lines::EncodeSvg(lines::DrawHachureStrokes(s, mesh, cam, {}, h, {}).visible, {})
                .find("layer-skeleton"),
            std::string::npos);
}

TEST(Skeleton, SceneKeysAreValidated) {
  const std::string base =
      "[dem]\npath = \"x.tif\"\n[view]\neasting_m = 0\nnorthing_m = 0\nelevation_m = 100\n";
  scene::Scene s = scene::ParseScene(base +
                                         "[style]\nskeleton = true\nskeleton_min_area_m2 = 5e5\n"
                                         "skeleton_ridges = false\nskeleton_samples_per_cell = 3\n",
                                     "s.toml");
  EXPECT_TRUE(s.hachures.skeleton.enabled);
  EXPECT_EQ(s.hachures.skeleton.minAreaM2, 5e5);
  EXPECT_FALSE(s.hachures.skeleton.ridges);
  EXPECT_EQ(s.hachures.skeleton.samplesPerSpan, 3);
  EXPECT_FALSE(scene::ParseScene(base, "s.toml").hachures.skeleton.enabled);
  for (const std::string bad :
       {"[style]\nskeleton = 1\n", "[style]\nskeleton_min_area_m2 = 0\n",
        "[style]\nskeleton_samples_per_cell = 9\n", "[style]\nsilhouettes = \"wavy\"\n"})
    test::ExpectSceneRefused(base + bad);
}

}  // namespace
}  // namespace penrelief
