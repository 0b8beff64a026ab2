// The contour generator on analytic surfaces: a Gaussian hill seen obliquely
// (every point on n . v = 0, one long chain, where the facet edges stay
// off that contour), a hill behind a hill (the far outline hidden where the near hill
// stands), and planes (no silhouette at all).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "render/lines/contour_generator.h"
#include "render/lines/fall_lines.h"
#include "render/lines/visibility.h"
#include "render/mesh/raster.h"
#include "render/mesh/tessellate.h"
#include "tests/support/terrain_fixtures.h"
#include "tests/support/test_util.h"

namespace penrelief {
namespace {

struct Silhouettes {
  lines::StrokeSet candidates, visible;
  lines::ContourStats stats;
};

// The contour generator (or with `facets` the mesh's facet-edge silhouettes)
// clipped to the mesh's mask.
Silhouettes Draw(const terrain::BSplineSurface& s, const terrain::Camera& cam,
                 bool facets = false) {
  mesh::TessellationParams tp;
  mesh::SurfaceMesh mesh = mesh::Tessellate(s, cam, tp);
  lines::VisibilityMask mask(mesh::RasterizeDepth(mesh, cam, 2), cam, 3e-4);
  Silhouettes out;
  if (facets) {
    BigVector<glm::vec3> normals = lines::FacetNormals(mesh);
    lines::ExtractSilhouettes(mesh, lines::FacetFacing(mesh, normals, cam.eye()), {},
                              out.candidates);
  } else {
    lines::ExtractContourGenerator(s, cam, {}, {}, {}, out.candidates, &out.stats);
  }
  out.visible = lines::ClipToVisible(out.candidates, mask, cam);
  return out;
}

std::vector<double> PieceLengths(const lines::StrokeSet& set) {
  std::vector<double> len;
  for (const lines::StrokeSet::Stroke& st : set.strokes) {
    double l = 0;
    for (uint32_t i = st.first; i + 1 < st.first + st.count; ++i)
      l += glm::distance(set.page[i], set.page[i + 1]);
    len.push_back(l);
  }
  std::sort(len.rbegin(), len.rend());
  return len;
}

using test::Gauss;

TEST(ContourGenerator, GaussianHillSeenObliquelyGivesOneLongChainOnTheExactContour) {
  auto hill = [](double x, double y) { return Gauss(x, y, 1000, 1000, 500, 300); };
  terrain::BSplineSurface s = test::SurfaceOf(81, 81, 25.0, hill);
  terrain::Camera cam(test::PageView({-1500, 1100, 350}, 90, 2, 40), {0, 0});
  Silhouettes c = Draw(s, cam);
  ASSERT_GT(c.stats.crossings, 50u);
  // Every vertex lies on the contour generator of the exact surface:
  // |n . v| / (|n| |v|) below 1e-6 (the refinement stops at 1e-9 or so).
  double worst = 0;
  for (const glm::dvec3& p : c.candidates.world) {
    std::optional<glm::dvec2> uv = lines::FastParamsAtXY(s, {p.x, p.y});
    ASSERT_TRUE(uv);
    worst = std::max(worst, std::abs(lines::ContourCosine(s, cam, *uv)));
  }
  EXPECT_LT(worst, 1e-6);

  // The contour generator is one chain, and its visible part one long
  // piece (the mask may cut specks where the flanks meet the plain at
  // grazing angles); the facet edges break it into more, shorter pieces.
  EXPECT_EQ(c.stats.chains, 1u);
  std::vector<double> smooth = PieceLengths(c.visible);
  ASSERT_FALSE(smooth.empty());
  double total = 0;
  for (double l : smooth) total += l;
  EXPECT_GT(smooth[0], 100.0) << "the hill's outline spans most of the 160 mm page";
  EXPECT_GT(smooth[0], 0.97 * total) << smooth.size() << " pieces";
  // The facet-edge silhouette follows the mesh's edges: its vertices lie
  // off the contour generator, by far more than the refinement's tolerance.
  Silhouettes f = Draw(s, cam, true);
  std::vector<double> facetCos;
  for (const glm::dvec3& p : f.candidates.world) {
    std::optional<glm::dvec2> uv = lines::FastParamsAtXY(s, {p.x, p.y});
    ASSERT_TRUE(uv);
    facetCos.push_back(std::abs(lines::ContourCosine(s, cam, *uv)));
  }
  ASSERT_FALSE(facetCos.empty());
  std::nth_element(facetCos.begin(), facetCos.begin() + facetCos.size() / 2, facetCos.end());
  EXPECT_GT(facetCos[facetCos.size() / 2], 1e-4) << "100 times the contour generator's bound";
}

TEST(ContourGenerator, HillBehindAHillHidesTheFarOutlineWhereTheNearHillStands) {
  auto nearHill = [](double x, double y) { return Gauss(x, y, 1000, 1000, 400, 200); };
  auto farHill = [](double x, double y) { return Gauss(x, y, 2600, 1250, 600, 300); };
  auto both = [&](double x, double y) { return nearHill(x, y) + farHill(x, y); };
  terrain::Camera cam(test::PageView({-500, 1250, 180}, 90, 2, 40), {0, 0});
  terrain::BSplineSurface s = test::SurfaceOf(141, 101, 25.0, both);
  terrain::BSplineSurface far = test::SurfaceOf(141, 101, 25.0, farHill);
  Silhouettes d = Draw(s, cam);
  Silhouettes alone = Draw(far, cam);

  // Hidden when the ray from the eye (a pixel higher: the mask passes points
  // within one of its samples of an outline) meets the surface before it.
  auto hidden = [&](const glm::dvec3& p) { return test::HiddenByTerrain(s, cam, p, 1.5, 30, 2); };
  size_t farSeen = 0;
  // Points on the plain seen at grazing angles (below 30 m) are left out:
  // there the mask passes what lies within a sample of the plain's outline.
  for (const glm::dvec3& p : d.visible.world) {
    if (p.z < 30) continue;
    EXPECT_FALSE(hidden(p)) << "a silhouette point behind the near hill at " << p.x << ", " << p.y;
    farSeen += p.x > 2000;
  }
  EXPECT_GT(farSeen, 200u);
  // Not vacuous: alone, the far hill's outline runs where the near hill now stands.
  size_t wouldBeHidden = 0;
  for (const glm::dvec3& p : alone.visible.world) wouldBeHidden += p.z >= 30 && hidden(p);
  EXPECT_GT(wouldBeHidden, 100u);
}

TEST(ContourGenerator, PlanesGiveNoSilhouette) {
  auto tilted = [](double x, double y) { return 0.3 * x + 0.1 * y; };
  terrain::BSplineSurface s = test::SurfaceOf(41, 41, 50.0, tilted);
  for (const terrain::Camera& cam :
       {terrain::Camera(test::PageView({-600, 1000, 1500}, 90, -20, 40), {0, 0}),
        terrain::Camera(test::PageView({1000, 1000, 5000}, 0, -90, 30), {0, 0})}) {
    Silhouettes c = Draw(s, cam);
    EXPECT_GT(c.stats.gridPoints, 100u);
    EXPECT_EQ(c.stats.crossings, 0u);
    EXPECT_TRUE(c.candidates.strokes.empty());
  }
  terrain::ViewParams ortho = test::PageView({1000, 1000, 5000}, 0, -90, 30);
  ortho.orthographic = true;
  ortho.mapScale = 10000;
  Silhouettes o = Draw(s, terrain::Camera(ortho, {0, 0}));
  EXPECT_TRUE(o.candidates.strokes.empty());
}

}  // namespace
}  // namespace penrelief
