// The far field (issue 13): views across whole DEMs model only what they
// draw. Facets the occluder hides are dropped without changing the depth
// mask, grazing slivers get about one facet per pixel, the facet count
// follows the image's pixels rather than the DEM's size, and the seen
// facets keep the screen-error bound.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "render/mesh/mesh_metrics.h"
#include "render/mesh/raster.h"
#include "render/mesh/tessellate.h"
#include "render/scene/pipeline.h"
#include "render/scene/starter_scene.h"
#include "tests/support/test_util.h"

namespace penrelief {
namespace {

scene::Scene SmallScene(const std::string& name, int width, int height) {
  scene::Scene scene = scene::LoadScene(test::SourcePath("bench/scenes/" + name + ".toml"));
  scene.view.widthPx = width;
  scene.view.heightPx = height;
  return scene;
}

TEST(FarField, DroppingHiddenFacetsLeavesTheDepthMaskAsItWas) {
  // The paper's Zion view over the whole DEM: mountains behind mountains.
  scene::Scene scene = SmallScene("zion_whole", 400, 250);
  scene::MeshJob dropped = scene::BuildMeshJob(scene);
  scene.tessellation.dropHiddenFacets = false;
  scene::MeshJob kept = scene::BuildMeshJob(scene);
  ASSERT_GT(dropped.tessellation.facetsHidden, 0u);
  EXPECT_EQ(kept.tessellation.facetsHidden, 0u);
  // Not vacuous: a large share of the kept mesh is hidden.
  EXPECT_LT(static_cast<double>(dropped.mesh.FacetCount()),
            0.8 * static_cast<double>(kept.mesh.FacetCount()));
  for (int ss : {1, 2}) {
    mesh::DepthRaster a = mesh::RasterizeDepth(dropped.mesh, dropped.camera, ss);
    mesh::DepthRaster b = mesh::RasterizeDepth(kept.mesh, kept.camera, ss);
    ASSERT_EQ(a.invDepth.size(), b.invDepth.size());
    size_t differ = 0;
    for (size_t i = 0; i < a.invDepth.size(); ++i) differ += a.invDepth[i] != b.invDepth[i];
    EXPECT_EQ(differ, 0u) << "supersample " << ss;
  }
}

TEST(FarField, BlockCullingCullsExactlyThePatchesWhoseHullsLieOutsideOnePlane) {
  // Tessellate culls 8 x 8 blocks of patches by their nodes' bounding box
  // before measuring any patch; the count must be the per-patch hull test's.
  scene::Scene scene = SmallScene("zion_whole", 400, 250);
  scene::MeshJob job = scene::BuildMeshJob(scene);
  ASSERT_TRUE(job.terrain.surface);
  const terrain::BSplineSurface& surface = *job.terrain.surface;
  const std::array<terrain::Plane, 5> planes = job.camera.FrustumPlanes();
  size_t culled = 0;
  for (int pv = 0; pv < surface.patchesV(); ++pv)
    for (int pu = 0; pu < surface.patchesU(); ++pu) {
      const std::array<glm::dvec3, 16> hull = surface.PatchHull(pu, pv);
      bool out = false;
      for (const terrain::Plane& plane : planes) {
        bool all = true;
        for (const glm::dvec3& p : hull) all = all && plane.Distance(p) < 0.0;
        out = out || all;
      }
      culled += out;
    }
  EXPECT_GT(culled, static_cast<size_t>(surface.patchesU() * surface.patchesV()) / 4);
  EXPECT_EQ(job.tessellation.patchesCulled, culled);
}

TEST(FarField, WholeDemViewsMakeAboutOneFacetPerCoveredPixelWithinTheErrorBound) {
  // At the size the targets are set for (1600 x 1000; penrelief_bench --only
  // farfield measures the same): 1.2 facets per covered pixel, 0.5 px.
  for (const char* name : {"zion_whole", "mongon_across"}) {
    scene::Scene scene = SmallScene(name, 1600, 1000);
    scene::MeshJob job = scene::BuildMeshJob(scene);
    ASSERT_TRUE(job.terrain.surface);
    mesh::ViewMeasure m = mesh::MeasureMeshInView(job.mesh, &*job.terrain.surface, job.camera);
    EXPECT_GT(m.coveredPixels, 900'000u) << name;
    EXPECT_LE(m.FacetsPerCoveredPixel(), 1.2) << name;
    // Counts rounded to the nearest, not up, must not undershoot the target either.
    EXPECT_GE(m.FacetsPerCoveredPixel(), 0.9) << name;
    EXPECT_LE(m.seenError.maxPx, 0.5) << name;
  }
}

TEST(FarField, TheGrazingTileViewStaysNearOneFacetPerCoveredPixel) {
  // N57E011 across (110 km of flat land from 300 m up) at 1600 x 1000: 1.17
  // facets per covered pixel when this was written (1.25 while each patch's
  // counts were rounded up); far blocks plan most of it.
  scene::Scene scene = SmallScene("n57e011_across", 1600, 1000);
  scene::MeshJob job = scene::BuildMeshJob(scene);
  ASSERT_TRUE(job.terrain.surface);
  mesh::ViewMeasure m = mesh::MeasureMeshInView(job.mesh, &*job.terrain.surface, job.camera);
  EXPECT_GT(m.coveredPixels, 850'000u);
  EXPECT_LE(m.FacetsPerCoveredPixel(), 1.2);
  EXPECT_LE(m.seenError.maxPx, 0.5);
  EXPECT_GT(job.tessellation.patchesFar, job.tessellation.patchesMeasured);
}

TEST(FarField, FacetsFollowTheImagesPixelsNotTheDemsSize) {
  // The same whole-DEM view at two sizes over the same control grid: four
  // times the pixels, about four times the facets. (Smaller images are
  // denser per pixel: more patches fall under a pixel, and each keeps a quad
  // unless a block of them can share one.)
  scene::Scene small = SmallScene("zion_whole", 200, 125);
  scene::Scene large = SmallScene("zion_whole", 400, 250);
  small.grid.levels = large.grid.levels = 1;  // a graded net follows the pixels too
  scene::MeshJob a = scene::BuildMeshJob(small), b = scene::BuildMeshJob(large);
  ASSERT_EQ(a.terrain.grid.z.size(), b.terrain.grid.z.size());
  mesh::ViewMeasure ma = mesh::MeasureMeshInView(a.mesh, nullptr, a.camera);
  mesh::ViewMeasure mb = mesh::MeasureMeshInView(b.mesh, nullptr, b.camera);
  EXPECT_LE(ma.FacetsPerCoveredPixel(), 1.3);  // 1.21 measured
  EXPECT_LE(mb.FacetsPerCoveredPixel(), 1.5);  // 1.36 measured
  const double ratio = static_cast<double>(mb.facets) / static_cast<double>(ma.facets);
  EXPECT_GT(ratio, 3.0);
  EXPECT_LT(ratio, 5.0);
}

TEST(FarField, ADemSeenAtAboutItsResolutionAPixelGetsNodesAboutTwoPixelsApart) {
  // SainteHelens (30 m) from its starter view at 700 x 437 px: about 27 m a
  // pixel at its nearest. Node sizes rounded down to a power of two kept the
  // 30 m data's own nodes, 1.1 px apart, and drew 2.2 facets per covered
  // pixel; the nearest power of two (60 m) draws 1.06.
  scene::Scene s = scene::StarterScene(test::SourcePath("data/SainteHelens.dem"), std::nullopt);
  s.view.widthPx = 700;
  s.view.heightPx = 437;
  scene::MeshJob job = scene::BuildMeshJob(s);
  ASSERT_TRUE(job.terrain.surface);
  // Every step is 60 m or more, but for one 30 m step an axis may take to
  // reach the 60 m lattice from its first node.
  const terrain::ControlGrid& g = job.terrain.grid;
  int finerX = 0, finerY = 0;
  for (int i = 0; i + 1 < g.nx; ++i) finerX += g.NodeX(i + 1) - g.NodeX(i) < 60.0 - 1e-6;
  for (int j = 0; j + 1 < g.ny; ++j) finerY += g.NodeY(j + 1) - g.NodeY(j) < 60.0 - 1e-6;
  EXPECT_LE(finerX, 1);
  EXPECT_LE(finerY, 1);
  const mesh::ViewMeasure m = mesh::MeasureMeshInView(job.mesh, &*job.terrain.surface, job.camera);
  EXPECT_GT(m.coveredPixels, 50'000u);
  EXPECT_LE(m.FacetsPerCoveredPixel(), 1.2);
  EXPECT_LE(m.seenError.maxPx, 0.5);
}

// Gentle swells over 30 km seen from 300 m, 2 degrees down (the N57E011
// view), with `bumps` metres of bumps 200 m across on top.
struct GrazingPlain {
  terrain::BSplineSurface surface;
  terrain::Camera camera;
};
GrazingPlain GrazingPlainWith(double bumps, int width = 800, int height = 500) {
  auto ground = [bumps](double x, double y) {
    constexpr double kTwoPi = 6.283185307179586;
    return 20.0 * std::sin(x / 900.0) * std::cos(y / 700.0) + 5.0 * std::sin(y / 230.0) +
           bumps * std::sin(kTwoPi * x / 200.0) * std::sin(kTwoPi * y / 200.0);
  };
  const terrain::ViewParams v = test::LookFrom({7500, 200, 300}, 0, -2, 40, {width, height});
  return {test::SurfaceOf(301, 601, 50.0, ground), terrain::Camera(v, {0, 0})};
}

TEST(FarField, AGrazingPlainGetsAboutOneFacetPerPixel) {
  // The grazing plain: far patches are slivers much thinner than a pixel.
  // Their edges stretch to the facet-size target, so the facets stay near
  // one per covered pixel (1.17 measured; 1.30 while each patch's counts
  // were rounded up, not to the nearest) and within the error bound.
  const GrazingPlain plain = GrazingPlainWith(0.0, 1600, 1000);
  mesh::TessellationParams p;
  mesh::SurfaceMesh mesh = mesh::Tessellate(plain.surface, plain.camera, p);
  mesh::ViewMeasure m = mesh::MeasureMeshInView(mesh, &plain.surface, plain.camera);
  ASSERT_GT(m.coveredPixels, 800'000u);
  EXPECT_LE(m.FacetsPerCoveredPixel(), 1.2);
  EXPECT_LE(m.seenError.maxPx, 0.5);
}

TEST(FarField, FarBlocksKeepTheDepthMaskAndTheErrorBoundOnEveryFacet) {
  // Most of what the view sees lies far away, where squares of patches are
  // planned as one without measuring each patch: every facet (not only the
  // seen ones) keeps the error bound, the depth mask is the one every patch
  // measured gives, and the facets are about as many.
  const GrazingPlain plain = GrazingPlainWith(0.0);
  mesh::TessellationParams p;
  mesh::TessellationStats far, each;
  mesh::SurfaceMesh withFar = mesh::Tessellate(plain.surface, plain.camera, p, &far);
  p.farBlocks = false;
  mesh::SurfaceMesh measured = mesh::Tessellate(plain.surface, plain.camera, p, &each);
  EXPECT_EQ(each.patchesFar, 0);
  EXPECT_GT(far.patchesFar, (far.patches - far.patchesCulled) / 2);
  EXPECT_LT(far.patchesMeasured, each.patchesMeasured / 2);
  EXPECT_LE(static_cast<double>(withFar.FacetCount()),
            1.05 * static_cast<double>(measured.FacetCount()));
  // Nor many fewer: a far block needing more cells than it has patches is
  // split, not given fewer cells than the facet-size target asks.
  EXPECT_GE(static_cast<double>(withFar.FacetCount()),
            0.9 * static_cast<double>(measured.FacetCount()));
  EXPECT_LE(mesh::MeasureTessellationError(withFar, plain.surface, plain.camera).maxPx,
            p.maxErrorPx);
  mesh::DepthRaster a = mesh::RasterizeDepth(withFar, plain.camera, 1);
  mesh::DepthRaster b = mesh::RasterizeDepth(measured, plain.camera, 1);
  ASSERT_EQ(a.invDepth.size(), b.invDepth.size());
  size_t covered = 0, differ = 0;
  for (size_t i = 0; i < a.invDepth.size(); ++i) {
    covered += b.invDepth[i] > 0;
    differ += (a.invDepth[i] > 0) != (b.invDepth[i] > 0);
  }
  ASSERT_GT(covered, a.invDepth.size() / 2);
  EXPECT_LT(differ, covered / 1000) << differ << " of " << covered << " covered pixels";
}

TEST(FarField, TheMeshIsTheSameOnAnyNumberOfThreads) {
  // Planning and connecting run in chunks on several threads; their results
  // (the edges too) merge in order.
  const GrazingPlain plain = GrazingPlainWith(2.0);
  mesh::TessellationParams p;
  p.threads = 1;
  const mesh::SurfaceMesh one = mesh::Tessellate(plain.surface, plain.camera, p);
  for (int threads : {2, 3, 7}) {
    p.threads = threads;
    const mesh::SurfaceMesh many = mesh::Tessellate(plain.surface, plain.camera, p);
    ASSERT_EQ(many.positions.size(), one.positions.size()) << threads;
    ASSERT_EQ(many.triangles.size(), one.triangles.size()) << threads;
    EXPECT_TRUE(std::equal(many.positions.begin(), many.positions.end(), one.positions.begin()))
        << threads;
    EXPECT_TRUE(std::equal(many.triangles.begin(), many.triangles.end(), one.triangles.begin()))
        << threads;
    ASSERT_EQ(many.edges.size(), one.edges.size()) << threads;
    EXPECT_TRUE(std::equal(many.edges.begin(), many.edges.end(), one.edges.begin(),
                           [](const mesh::MeshEdge& a, const mesh::MeshEdge& b) {
                             return a.v[0] == b.v[0] && a.v[1] == b.v[1] && a.f[0] == b.f[0] &&
                                    a.f[1] == b.f[1];
                           }))
        << threads;
  }
}

TEST(FarField, FarBlocksHoldTheErrorBoundOverDetailTheirSamplesMiss) {
  // Bumps of 6 m, 200 m across: a block's samples, 200 m apart or more, all
  // fall where the bumps cross zero. Planned from its samples alone, the far
  // field was 1.02 px off; the control net's bound keeps it within 0.5 px.
  const GrazingPlain plain = GrazingPlainWith(6.0);
  mesh::TessellationParams p;
  mesh::SurfaceMesh mesh = mesh::Tessellate(plain.surface, plain.camera, p);
  EXPECT_LE(mesh::MeasureTessellationError(mesh, plain.surface, plain.camera).maxPx, p.maxErrorPx);
}

}  // namespace
}  // namespace penrelief
