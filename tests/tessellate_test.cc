// View-dependent tessellation: watertight, oriented, about the asked facet
// size on screen, culled to the view, within the error bound, and unbiased.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <set>

#include "render/mesh/mesh_metrics.h"
#include "render/mesh/raster.h"
#include "render/mesh/tessellate.h"
#include "tests/support/test_util.h"

namespace penrelief {
namespace {

auto Hills = [](double x, double y) {
  return 200.0 + 60.0 * std::sin(x / 300.0) * std::cos(y / 260.0) + 0.05 * x;
};

terrain::ViewParams Oblique() {
  return test::LookFrom({1500, -800, 900}, 10, -25, 60, {400, 250});
}

// Boundary edges of a mesh that do not lie on the parameter domain's border.
size_t InteriorBoundaryEdges(const mesh::SurfaceMesh& m, const terrain::BSplineSurface& s) {
  size_t n = 0;
  auto onBorder = [&](double t, double max) {
    return std::abs(t) < 1e-12 || std::abs(t - max) < 1e-12;
  };
  for (const mesh::MeshEdge& e : m.edges) {
    if (e.f[1] != mesh::kNoFacet) continue;
    glm::dvec2 a = m.uvs[e.v[0]], b = m.uvs[e.v[1]];
    bool border = (onBorder(a.x, s.uMax()) && onBorder(b.x, s.uMax()) && a.x == b.x) ||
                  (onBorder(a.y, s.vMax()) && onBorder(b.y, s.vMax()) && a.y == b.y);
    if (!border) ++n;
  }
  return n;
}

TEST(Tessellate, WholeSurfaceInViewIsAWatertightOrientedDisk) {
  // Everything in view, with density varying strongly across patches.
  terrain::BSplineSurface s = test::SurfaceOf(40, 30, 50.0, Hills);
  terrain::ViewParams v = test::LookFrom({975, -1400, 2400}, 10, -45, 100, {400, 250});
  terrain::Camera cam(v, {0, 0});
  mesh::TessellationStats st;
  mesh::SurfaceMesh m = mesh::Tessellate(s, cam, {}, &st);
  ASSERT_EQ(st.patchesCulled, 0);
  ASSERT_EQ(st.facetsCulled, 0u);
  // Euler characteristic of a disk, and no boundary inside the domain: no cracks.
  long long chi = static_cast<long long>(m.VertexCount()) - static_cast<long long>(m.edges.size()) +
                  static_cast<long long>(m.FacetCount());
  EXPECT_EQ(chi, 1);
  EXPECT_EQ(InteriorBoundaryEdges(m, s), 0u);
  // Every undirected edge once; facets counter-clockwise seen from above.
  std::set<std::pair<uint32_t, uint32_t>> seen;
  for (const mesh::MeshEdge& e : m.edges)
    EXPECT_TRUE(seen.insert({std::min(e.v[0], e.v[1]), std::max(e.v[0], e.v[1])}).second);
  for (size_t f = 0; f < m.FacetCount(); ++f)
    EXPECT_GT(mesh::FacetCross(m, static_cast<uint32_t>(f)).z, 0.0);
  // Vertices lie on the exact surface at their parameters.
  for (size_t i = 0; i < m.VertexCount(); i += 97)
    EXPECT_LT(glm::length(m.positions[i] - s.Position(m.uvs[i].x, m.uvs[i].y)), 1e-9);
  // Patches of different density do meet: the test would be trivial otherwise.
  std::set<double> steps;
  for (const mesh::MeshEdge& e : m.edges)
    steps.insert(std::round(1e6 * std::abs(m.uvs[e.v[1]].x - m.uvs[e.v[0]].x)));
  EXPECT_GT(steps.size(), 5u);
}

TEST(Tessellate, FacetsAreAboutTheAskedScreenSizeAndDenseNearCoarseFar) {
  terrain::BSplineSurface s =
      test::SurfaceOf(60, 60, 50.0, [](double x, double y) { return 0.02 * x + 0.01 * y; });
  terrain::ViewParams v = test::LookFrom({1500, 1500, 1500}, 10, -90, 40, {400, 250});
  terrain::Camera cam(v, {0, 0});
  for (double fpp : {0.25, 1.0, 4.0}) {
    mesh::TessellationParams p;
    p.facetsPerPixel = fpp;
    mesh::SurfaceMesh m = mesh::Tessellate(s, cam, p);
    mesh::DepthRaster r = mesh::RasterizeDepth(m, cam, 1);
    double perPixel =
        static_cast<double>(m.FacetCount()) / static_cast<double>(mesh::CoveredPixels(r));
    // 1.12, 0.97 and 1.02 times fpp measured.
    EXPECT_GT(perPixel, 0.8 * fpp) << fpp;
    EXPECT_LT(perPixel, 1.25 * fpp) << fpp;
  }
  // An oblique view: ground facets grow with distance, screen facets do not.
  terrain::Camera oblique(Oblique(), {0, 0});
  mesh::SurfaceMesh m = mesh::Tessellate(s, oblique, {});
  double nearArea = 0, farArea = 0;
  size_t nearN = 0, farN = 0;
  for (size_t f = 0; f < m.FacetCount(); ++f) {
    const auto& t = m.triangles[f];
    glm::dvec3 c = (m.positions[t[0]] + m.positions[t[1]] + m.positions[t[2]]) / 3.0;
    double d = oblique.Depth(c);
    double a = 0.5 * glm::length(mesh::FacetCross(m, static_cast<uint32_t>(f)));
    if (d < 1500) nearArea += a, ++nearN;
    if (d > 2500) farArea += a, ++farN;
  }
  ASSERT_GT(nearN, 0u);
  ASSERT_GT(farN, 0u);
  EXPECT_GT(farArea / farN, 2.0 * nearArea / nearN);
}

TEST(Tessellate, AMapStraightDownGetsTheAskedFacetSize) {
  // Parallel rays: a patch's size and bend on the page do not depend on the
  // eye's height (perspective from the eye asked zion_map for 44 M facets).
  terrain::BSplineSurface s = test::SurfaceOf(60, 60, 50.0, Hills);
  for (double height : {1000.0, 30000.0}) {
    terrain::ViewParams v = test::LookFrom({1500, 1500, height}, 0, -90, 40, {400, 250});
    v.orthographic = true;
    v.mapScale = 10000;
    terrain::Camera cam(v, {0, 0});
    mesh::TessellationStats stats;
    mesh::SurfaceMesh m = mesh::Tessellate(s, cam, {}, &stats);
    mesh::DepthRaster r = mesh::RasterizeDepth(m, cam, 1);
    const double perPixel =
        static_cast<double>(m.FacetCount()) / static_cast<double>(mesh::CoveredPixels(r));
    EXPECT_GT(perPixel, 0.8) << height;
    EXPECT_LT(perPixel, 1.25) << height;
    EXPECT_EQ(stats.budgetFacets, 0u) << height;
  }
}

TEST(Tessellate, SkipsWhatIsBehindOrBesideTheCamera) {
  terrain::BSplineSurface s = test::SurfaceOf(60, 60, 50.0, Hills);
  // In the middle, looking north and down.
  terrain::ViewParams v = test::LookFrom({1500, 1500, 700}, 10, -25, 40, {400, 250});
  terrain::Camera cam(v, {0, 0});
  mesh::TessellationStats st;
  mesh::SurfaceMesh m = mesh::Tessellate(s, cam, {}, &st);
  EXPECT_GT(st.patchesCulled, st.patches / 2);
  auto planes = cam.FrustumPlanes();
  for (const auto& t : m.triangles) {
    bool allOut = false;
    for (const terrain::Plane& pl : planes) {
      bool out = true;
      for (uint32_t vi : t) out &= pl.Distance(m.positions[vi]) < 0;
      allOut |= out;
    }
    EXPECT_FALSE(allOut);
  }
  for (const glm::dvec3& p : m.positions) EXPECT_GT(cam.Depth(p), -100.0);
}

TEST(Tessellate, ScreenErrorStaysWithinTheBound) {
  terrain::BSplineSurface s = test::SurfaceOf(50, 50, 50.0, Hills);
  terrain::Camera cam(Oblique(), {0, 0});
  for (double maxErr : {0.5, 0.2}) {
    mesh::TessellationParams p;
    p.facetsPerPixel = 0.1;  // coarse, so the error bound is what refines
    p.maxErrorPx = maxErr;
    mesh::SurfaceMesh m = mesh::Tessellate(s, cam, p);
    mesh::TessellationError e = mesh::MeasureTessellationError(m, s, cam);
    EXPECT_GT(e.samples, 1000u);
    EXPECT_LT(e.maxPx, maxErr) << maxErr;
  }
}

TEST(Tessellate, GridTopologyHasNoDiagonalBiasWhereDelaunayHasOne) {
  // Regular samples are co-circular; Delaunay's tie-break then leans one way.
  terrain::BSplineSurface s =
      test::SurfaceOf(30, 30, 50.0, [](double x, double y) { return 0.1 * x + 0.05 * y; });
  terrain::ViewParams v = test::LookFrom({725, 725, 1200}, 0, -90, 60, {400, 250});
  terrain::Camera cam(v, {0, 0});
  mesh::TessellationParams p;
  p.jitter = 0.0;
  p.topology = mesh::Topology::Grid;
  mesh::SurfaceMesh grid = mesh::Tessellate(s, cam, p);
  p.topology = mesh::Topology::Delaunay;
  mesh::SurfaceMesh delaunay = mesh::Tessellate(s, cam, p);
  p.jitter = 0.3;
  mesh::SurfaceMesh jittered = mesh::Tessellate(s, cam, p);
  EXPECT_NEAR(mesh::DiagonalBalance(grid), 0.5, 0.05);
  EXPECT_NEAR(mesh::DiagonalBalance(jittered), 0.5, 0.05);
  EXPECT_GT(std::abs(mesh::DiagonalBalance(delaunay) - 0.5), 0.3);
  // All three cover the same surface.
  for (const mesh::SurfaceMesh* m : {&grid, &delaunay, &jittered}) {
    mesh::DepthRaster r = mesh::RasterizeDepth(*m, cam, 1);
    EXPECT_EQ(mesh::CoveredPixels(r), 400u * 250u);
  }
}

TEST(Tessellate, FacetsTileTheGroundExactlyOnce) {
  // A valid triangulation of the whole surface covers its ground rectangle
  // once: facet areas sum to the rectangle's area, and none is clockwise.
  // Overlapping facets (a jittered quad split along a diagonal outside it, or
  // a thin facet flipped where x(u) is not linear near the clamped edges) add area.
  for (auto f :
       {std::function<double(double, double)>([](double, double y) { return 500.0 + 0.3 * y; }),
        std::function<double(double, double)>(Hills)}) {
    terrain::BSplineSurface s = test::SurfaceOf(40, 40, 50.0, f);
    for (double jitter : {0.3, 0.45}) {
      terrain::ViewParams v = test::LookFrom({975, -1400, 2600}, 10, -50, 100, {400, 250});
      terrain::Camera cam(v, {0, 0});
      mesh::TessellationParams p;
      p.jitter = jitter;
      mesh::TessellationStats st;
      mesh::SurfaceMesh m = mesh::Tessellate(s, cam, p, &st);
      ASSERT_EQ(st.patchesCulled, 0);
      ASSERT_EQ(st.facetsCulled, 0u);
      double sum = 0;
      size_t clockwise = 0;
      for (size_t k = 0; k < m.FacetCount(); ++k) {
        double z = mesh::FacetCross(m, static_cast<uint32_t>(k)).z;
        sum += 0.5 * std::abs(z);
        clockwise += z <= 0;
      }
      EXPECT_EQ(clockwise, 0u) << "jitter " << jitter;
      EXPECT_NEAR(sum, 1950.0 * 1950.0, 1e-6 * 1950.0 * 1950.0) << "jitter " << jitter;
    }
  }
}

TEST(Tessellate, OcclusionCoarsensOnlyWhatNearerTerrainHides) {
  // A low ridge close by hides most of a broad hill behind it.
  auto f = [](double x, double y) {
    double ridge = 250.0 * std::exp(-(y - 600) * (y - 600) / (2 * 120.0 * 120.0));
    double hill = 400.0 * std::exp(-((x - 1000) * (x - 1000) + (y - 1600) * (y - 1600)) /
                                   (2 * 350.0 * 350.0));
    return ridge + hill;
  };
  terrain::BSplineSurface s = test::SurfaceOf(81, 91, 25.0, f);
  terrain::ViewParams v = test::LookFrom({1000, -300, 200}, 0, 2, 50, {400, 250});
  terrain::Camera cam(v, {0, 0});
  mesh::TessellationParams on, off;
  off.occlusionCulling = false;
  mesh::TessellationStats stOn, stOff;
  mesh::SurfaceMesh a = mesh::Tessellate(s, cam, on, &stOn),
                    b = mesh::Tessellate(s, cam, off, &stOff);
  EXPECT_GT(stOn.patchesOccluded, 100);
  EXPECT_EQ(stOff.patchesOccluded, 0);
  EXPECT_LT(a.FacetCount(), b.FacetCount() * 8 / 10);
  // What the camera sees keeps its full density: the same screen error bound
  // on seen facets, and the same seen area.
  mesh::DepthRaster ra = mesh::RasterizeDepth(a, cam, 1, true),
                    rb = mesh::RasterizeDepth(b, cam, 1, true);
  EXPECT_LT(mesh::MeasureTessellationError(a, s, cam, &ra).maxPx, on.maxErrorPx);
  EXPECT_EQ(mesh::CoveredPixels(ra), mesh::CoveredPixels(rb));
  size_t seenA = 0, seenB = 0;
  std::set<uint32_t> facetsA(ra.facet.begin(), ra.facet.end()),
      facetsB(rb.facet.begin(), rb.facet.end());
  seenA = facetsA.size();
  seenB = facetsB.size();
  EXPECT_NEAR(static_cast<double>(seenA), static_cast<double>(seenB),
              0.02 * static_cast<double>(seenB));
}

TEST(Tessellate, NoFacetsOverlapAcrossRandomViewsAndJitter) {
  // Overlapping facets leave two same-direction half-edges on one vertex
  // pair, which adjacency records as two edges. Seeded random views, with the
  // default jitter and the largest allowed.
  terrain::BSplineSurface s = test::SurfaceOf(50, 50, 50.0, Hills);
  std::mt19937 rng(20261213);
  std::uniform_real_distribution<double> U(0, 1);
  for (int trial = 0; trial < 40; ++trial) {
    // One declaration, its draws in order: easting, northing, elevation, then the angles.
    const double east = 100 + 2200 * U(rng), north = -1500 + 2500 * U(rng),
                 up = 350 + 1500 * U(rng), azimuth = 360 * U(rng), altitude = -60 * U(rng),
                 fov = 20 + 100 * U(rng);
    terrain::ViewParams v = test::LookFrom({east, north, up}, azimuth, altitude, fov, {400, 250});
    terrain::Camera cam(v, {0, 0});
    for (double jitter : {0.3, 0.45}) {
      mesh::TessellationParams p;
      p.jitter = jitter;
      mesh::SurfaceMesh m = mesh::Tessellate(s, cam, p);
      std::set<std::pair<uint32_t, uint32_t>> pairs;
      size_t repeated = 0;
      for (const mesh::MeshEdge& e : m.edges)
        repeated += !pairs.insert({std::min(e.v[0], e.v[1]), std::max(e.v[0], e.v[1])}).second;
      EXPECT_EQ(repeated, 0u) << "trial " << trial << ", jitter " << jitter;
    }
  }
}

TEST(Tessellate, DelaunayTopologyIsAValidTin) {
  terrain::BSplineSurface s = test::SurfaceOf(30, 30, 50.0, Hills);
  terrain::Camera cam(Oblique(), {0, 0});
  mesh::TessellationParams p;
  p.topology = mesh::Topology::Delaunay;
  mesh::SurfaceMesh m = mesh::Tessellate(s, cam, p);
  ASSERT_GT(m.FacetCount(), 1000u);
  for (size_t f = 0; f < m.FacetCount(); ++f)
    EXPECT_GT(mesh::FacetCross(m, static_cast<uint32_t>(f)).z, 0.0);
  for (const mesh::MeshEdge& e : m.edges) EXPECT_NE(e.f[0], e.f[1]);
}

TEST(Rasterizer, SharedEdgesLeaveNoGaps) {
  // A fan of thin facets around a centre: the fixed-point top-left rule must
  // leave no sample inside the polygon unwritten.
  mesh::SurfaceMesh m;
  m.positions.push_back({0, 0, 0});
  m.normals.push_back({0, 0, 1});
  m.uvs.push_back({0, 0});
  const int n = 37;
  for (int k = 0; k < n; ++k) {
    double a = 2 * std::numbers::pi * k / n;
    m.positions.push_back({300 * std::cos(a), 300 * std::sin(a), 0});
    m.normals.push_back({0, 0, 1});
    m.uvs.push_back({0, 0});
  }
  for (int k = 0; k < n; ++k)
    m.triangles.push_back(
        {0, static_cast<uint32_t>(1 + k), static_cast<uint32_t>(1 + (k + 1) % n)});
  mesh::BuildEdges(m);
  terrain::ViewParams v = test::LookFrom({0, 0, 1000}, 0, -90, 60, {200, 200});
  terrain::Camera cam(v, {0, 0});
  mesh::DepthRaster r = mesh::RasterizeDepth(m, cam, 2, true);
  // Count samples inside the polygon that no facet wrote: there must be none.
  size_t holes = 0, inside = 0;
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x) {
      glm::dvec3 d = cam.RayDirection({(x + 0.5) / 2.0, (y + 0.5) / 2.0});
      glm::dvec3 p = cam.eye() + d * (-cam.eye().z / d.z);
      if (glm::length(glm::dvec2(p)) < 300 * std::cos(std::numbers::pi / n) - 1.0) {
        ++inside;
        holes += r.facet[r.Index(x, y)] == mesh::kNoFacet;
        EXPECT_NEAR(1.0 / r.invDepth[r.Index(x, y)], 1000.0, 1e-2);
      }
    }
  EXPECT_GT(inside, 10000u);
  EXPECT_EQ(holes, 0u);
}

}  // namespace
}  // namespace penrelief

namespace penrelief {
namespace {

TEST(Tessellate, EdgesBuiltWhileTessellatingAreBuildEdgesOfTheMesh) {
  // The edge list the tessellation builds as it settles facets is the one
  // BuildEdges makes from the finished mesh, edge for edge and in order: on
  // rough terrain seen obliquely (culled, occluded, jittered), regular grids,
  // merged far blocks, Delaunay, and random hills.
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int meshes = 0;
  for (int k = 0; k < 6; ++k) {
    const double a = 40 + 80 * u(rng), bx = 150 + 300 * u(rng), by = 150 + 300 * u(rng);
    terrain::BSplineSurface s = test::SurfaceOf(60, 50, 50.0, [&](double x, double y) {
      return 200.0 + a * std::sin(x / bx) * std::cos(y / by) + 0.1 * a * std::sin(x / 37.0);
    });
    terrain::Camera cam(Oblique(), {0, 0});
    for (int variant = 0; variant < 3; ++variant) {
      mesh::TessellationParams p;
      p.jitter = variant == 1 ? 0.0 : 0.3;
      if (variant == 2) p.topology = k % 2 ? mesh::Topology::Delaunay : mesh::Topology::Grid;
      if (variant == 2) p.facetsPerPixel = 0.05;  // merged blocks and far blocks
      mesh::SurfaceMesh m = mesh::Tessellate(s, cam, p);
      if (m.Empty()) continue;
      ++meshes;
      mesh::SurfaceMesh again = m;
      mesh::BuildEdges(again);
      ASSERT_EQ(m.edges.size(), again.edges.size()) << k << " " << variant;
      for (size_t e = 0; e < m.edges.size(); ++e) {
        ASSERT_EQ(m.edges[e].v[0], again.edges[e].v[0]) << k << " " << variant << " edge " << e;
        ASSERT_EQ(m.edges[e].v[1], again.edges[e].v[1]);
        ASSERT_EQ(m.edges[e].f[0], again.edges[e].f[0]);
        ASSERT_EQ(m.edges[e].f[1], again.edges[e].f[1]);
      }
    }
  }
  EXPECT_GE(meshes, 15);
}

}  // namespace
}  // namespace penrelief

namespace penrelief {
namespace {

TEST(RasterizeDepth, BandsOfRowsOnAnyNumberOfThreadsGiveTheSameRaster) {
  // Facets straddling band boundaries step over the rows above the band as
  // one band would, so depth and facet ids agree sample for sample.
  terrain::BSplineSurface s = test::SurfaceOf(60, 50, 50.0, Hills);
  terrain::ViewParams v = Oblique();
  v.heightPx = 251;  // bands of unequal rows
  terrain::Camera cam(v, {0, 0});
  const mesh::SurfaceMesh m = mesh::Tessellate(s, cam, {});
  ASSERT_FALSE(m.Empty());
  for (int ss : {1, 2}) {
    mesh::DepthRaster one = mesh::RasterizeDepth(m, cam, ss, true);
    one.invDepth.assign(one.invDepth.size(), 0.0f);
    one.facet.assign(one.facet.size(), mesh::kNoFacet);
    mesh::RasterizeDepthInto(one, m, cam, 1);
    for (int threads : {2, 3, 7}) {
      mesh::DepthRaster many = one;
      many.invDepth.assign(many.invDepth.size(), 0.0f);
      many.facet.assign(many.facet.size(), mesh::kNoFacet);
      mesh::RasterizeDepthInto(many, m, cam, threads);
      EXPECT_TRUE(many.invDepth == one.invDepth) << ss << " " << threads;
      EXPECT_TRUE(many.facet == one.facet) << ss << " " << threads;
    }
    EXPECT_GT(mesh::CoveredPixels(one), 1000u);
  }
}

}  // namespace
}  // namespace penrelief

namespace penrelief {
namespace {

TEST(Tessellate, DroppingFacetsKeepsTheEdgesBuildEdgesWouldMake) {
  // Random holes and a cut-off side: the kept edges, the new boundary seen
  // from the facet that stays, and their order are BuildEdges' of the rest.
  terrain::BSplineSurface s = test::SurfaceOf(60, 50, 50.0, Hills);
  terrain::Camera cam(Oblique(), {0, 0});
  const mesh::SurfaceMesh whole = mesh::Tessellate(s, cam, {});
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (double share : {0.01, 0.2, 0.7}) {
    BigVector<uint8_t> drop(whole.FacetCount());
    for (size_t f = 0; f < drop.size(); ++f)
      drop[f] = u(rng) < share || whole.positions[whole.triangles[f][0]].x > 2500.0;
    mesh::SurfaceMesh cut = whole;
    mesh::DropFacets(cut, drop);
    mesh::SurfaceMesh rebuilt = whole;
    size_t f = 0;
    mesh::KeepFacets(rebuilt, [&](const auto&) { return !drop[f++]; });
    mesh::BuildEdges(rebuilt);
    ASSERT_EQ(cut.triangles, rebuilt.triangles) << share;
    ASSERT_EQ(cut.positions, rebuilt.positions) << share;
    ASSERT_EQ(cut.edges.size(), rebuilt.edges.size()) << share;
    for (size_t e = 0; e < cut.edges.size(); ++e) {
      ASSERT_EQ(cut.edges[e].v[0], rebuilt.edges[e].v[0]) << share << " edge " << e;
      ASSERT_EQ(cut.edges[e].v[1], rebuilt.edges[e].v[1]);
      ASSERT_EQ(cut.edges[e].f[0], rebuilt.edges[e].f[0]);
      ASSERT_EQ(cut.edges[e].f[1], rebuilt.edges[e].f[1]);
    }
  }
}

}  // namespace
}  // namespace penrelief
