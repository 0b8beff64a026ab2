// The GPU surface mask against its CPU reference, RasterizeDepth of the
// tessellated mesh: analytic scenes (a plane, a Gaussian hill, a hill behind a
// hill) and Figure 13 at a small size, agreeing on at least 99.5% of covered
// samples in the visibility test's own terms (render/lines/mask_compare.h).
#include <cmath>
#include <map>
#include <tuple>

#include <gtest/gtest.h>

#include "render/gl/mesh_depth.h"
#include "render/gl/preview_model.h"
#include "render/gl/surface_mask.h"
#include "render/lines/mask_compare.h"
#include "render/scene/pipeline.h"
#include "tests/support/gl_context.h"
#include "tests/support/terrain_fixtures.h"
#include "tests/support/test_util.h"

namespace penrelief {
namespace {

constexpr double kAgreement = 0.995;

terrain::ViewParams Oblique() {
  return test::LookFrom({1500, -1500, 1200}, 0, -25, 60, {320, 200});
}

// A 600 m Gaussian hill on a 100 m plain, in the middle of a 3 km square.
terrain::BSplineSurface OneHill() {
  return test::SurfaceOf(60, 60, 50.0, [](double x, double y) {
    return 100.0 + test::Gauss(x, y, 1500, 1500, 600, 400);
  });
}

struct Pair {
  mesh::DepthRaster cpu, gpu;
  lines::MaskAgreement agreement;
};

Pair Masks(const terrain::BSplineSurface& s, const terrain::Camera& cam,
           const mesh::TessellationParams& tp, int ss) {
  Pair p;
  p.cpu = mesh::RasterizeDepth(mesh::Tessellate(s, cam, tp), cam, ss);
  p.gpu = render_gl::RasterizeDepthGl(s, cam, tp, ss);
  p.agreement = lines::CompareMasks(p.cpu, p.gpu, lines::MaskParams{}.depthTolerance);
  return p;
}

void ExpectAgree(const Pair& p, double minCoveredShare) {
  const lines::MaskAgreement& a = p.agreement;
  EXPECT_GE(a.Share(), kAgreement) << "covered " << a.covered << ", agreeing " << a.agreeing
                                   << ", only CPU " << a.onlyA << ", only GPU " << a.onlyB;
  EXPECT_GE(static_cast<double>(a.covered) / p.cpu.invDepth.size(), minCoveredShare);
}

TEST(GlMask, PlaneAgreesWithTheCpuMask) {
  PENRELIEF_REQUIRE_GL();
  terrain::BSplineSurface s =
      test::SurfaceOf(60, 60, 50.0, [](double x, double y) { return 100.0 + 0.05 * x + 0.02 * y; });
  terrain::Camera cam(Oblique(), {0, 0});
  Pair p = Masks(s, cam, {}, 2);
  ExpectAgree(p, 0.3);
  // On a plane the two depths agree far closer than the tolerance.
  double worst = 0;
  for (size_t i = 0; i < p.cpu.invDepth.size(); ++i)
    if (p.cpu.invDepth[i] > 0 && p.gpu.invDepth[i] > 0)
      worst = std::max(worst, std::abs(p.cpu.invDepth[i] / p.gpu.invDepth[i] - 1.0));
  EXPECT_LT(worst, 1e-4);
}

TEST(GlMask, GaussianHillAgreesWithTheCpuMask) {
  PENRELIEF_REQUIRE_GL();
  terrain::BSplineSurface s = OneHill();
  terrain::ViewParams v = Oblique();
  v.altitudeDeg = -15;
  v.elevationM = 900;
  terrain::Camera cam(v, {0, 0});
  ExpectAgree(Masks(s, cam, {}, 2), 0.3);
}

TEST(GlMask, HillBehindAHillAgreesWithTheCpuMask) {
  PENRELIEF_REQUIRE_GL();
  // A low hill in front of a high one, on the view axis: the near one hides the far one's foot.
  terrain::BSplineSurface s = test::SurfaceOf(80, 80, 50.0, [](double x, double y) {
    auto hill = [&](double cx, double cy, double h, double r) {
      double dx = x - cx, dy = y - cy;
      return h * std::exp(-(dx * dx + dy * dy) / (2 * r * r));
    };
    return hill(2000, 1200, 500, 300) + hill(2000, 2800, 900, 450);
  });
  terrain::ViewParams v = test::LookFrom({2000, -600, 700}, 0, -8, 50, {320, 200});
  terrain::Camera cam(v, {0, 0});
  Pair p = Masks(s, cam, {}, 2);
  ExpectAgree(p, 0.2);
  // The near hill's outline hides the far hill: depth jumps by a fifth between vertical neighbours.
  size_t jumps = 0;
  for (int y = 1; y < p.cpu.height; ++y)
    for (int x = 0; x < p.cpu.width; ++x) {
      float above = p.cpu.invDepth[p.cpu.Index(x, y - 1)], here = p.cpu.invDepth[p.cpu.Index(x, y)];
      if (above > 0 && here > 1.2f * above) ++jumps;
    }
  EXPECT_GT(jumps, 100u);
}

TEST(GlMask, AGradedNetAgreesWithTheCpuMask) {
  PENRELIEF_REQUIRE_GL();
  // The multi-resolution net (graded_grid.h): columns and rows 25 m apart
  // near the south-west corner, then 50 m, then 100 m, each on its lattice.
  auto axis = [] {
    std::vector<double> v;
    for (double x = 0, step = 25; x <= 3000; x += step) {
      v.push_back(x);
      step = x >= 1200 ? 100 : (x >= 500 ? 50 : 25);
    }
    return v;
  };
  terrain::ControlNet net;
  net.xs = axis();
  net.ys = axis();
  for (double y : net.ys)
    for (double x : net.xs) net.z.push_back(100.0 + test::Gauss(x, y, 1500, 1500, 600, 400));
  terrain::BSplineSurface s(std::move(net));
  terrain::ViewParams v = Oblique();
  v.altitudeDeg = -15;
  v.elevationM = 900;
  terrain::Camera cam(v, {0, 0});
  ExpectAgree(Masks(s, cam, {}, 2), 0.3);
}

TEST(GlMask, Fig13SmallAgreesWithTheCpuMask) {
  PENRELIEF_REQUIRE_GL();
  scene::Scene scene = test::SmallFig13();
  scene::MeshJob job = scene::BuildMeshJob(scene);
  ASSERT_TRUE(job.terrain.surface);
  mesh::DepthRaster cpu = mesh::RasterizeDepth(job.mesh, job.camera, scene.mask.supersample);
  mesh::DepthRaster gpu = render_gl::RasterizeDepthGl(*job.terrain.surface, job.camera,
                                                      scene.tessellation, scene.mask.supersample);
  Pair p{std::move(cpu), std::move(gpu), {}};
  p.agreement = lines::CompareMasks(p.cpu, p.gpu, scene.mask.depthTolerance);
  ExpectAgree(p, 0.5);
}

TEST(GlMask, CoarseMeshDrawnAsTrianglesAgreesWithItsCpuMask) {
  // The preview's coarse frames: the coarse mesh's own triangles on the GPU
  // against RasterizeDepth of the same mesh, for Figure 13 and a close view.
  PENRELIEF_REQUIRE_GL();
  scene::Scene scene = test::SmallFig13();
  scene::MeshJob job = scene::BuildMeshJob(scene);
  ASSERT_TRUE(job.terrain.surface);
  mesh::TessellationParams coarse = scene.tessellation;
  coarse.facetsPerPixel = render_gl::kCoarseFacetsPerPixel;
  coarse.maxErrorPx = render_gl::kCoarseMaxErrorPx;
  terrain::ViewParams steep = job.camera.params();  // looking down, wider
  steep.altitudeDeg = -12;
  steep.fovDeg = 40;
  for (const terrain::ViewParams& v : {job.camera.params(), steep}) {
    terrain::Camera cam(v, job.camera.originXY());
    mesh::SurfaceMesh mesh = mesh::Tessellate(*job.terrain.surface, cam, coarse);
    const int ss = scene.mask.supersample;
    gl::Framebuffer fb(cam.width() * ss, cam.height() * ss,
                       {.samples = 0, .depth = true, .color = false});
    render_gl::GlMeshDepth gpu;
    gpu.Draw(mesh, cam, fb);
    Pair p{mesh::RasterizeDepth(mesh, cam, ss), render_gl::ReadDepthRaster(fb, cam, ss), {}};
    p.agreement = lines::CompareMasks(p.cpu, p.gpu, scene.mask.depthTolerance);
    ExpectAgree(p, 0.2);
  }
}

TEST(GlMask, AShiftedViewDisagrees) {
  PENRELIEF_REQUIRE_GL();
  // The measure can fail: the same hill seen from 20 m further east is another mask.
  terrain::BSplineSurface s = OneHill();
  terrain::ViewParams v = Oblique();
  terrain::Camera cam(v, {0, 0});
  v.eastingM += 20;
  terrain::Camera moved(v, {0, 0});
  mesh::DepthRaster cpu = mesh::RasterizeDepth(mesh::Tessellate(s, cam, {}), cam, 2);
  mesh::DepthRaster gpu = render_gl::RasterizeDepthGl(s, moved, {}, 2);
  EXPECT_LT(lines::CompareMasks(cpu, gpu, lines::MaskParams{}.depthTolerance).Share(), 0.9);
}

TEST(GlPatches, NeighboursShareEdgeLevelsWithinTheGlLimit) {
  // Pure CPU: the GL patches of a plan meet edge to edge with equal levels.
  terrain::BSplineSurface s = test::SurfaceOf(40, 40, 50.0, [](double x, double y) {
    return 200.0 + 80.0 * std::sin(x / 200.0) * std::cos(y / 170.0);
  });
  terrain::ViewParams v = Oblique();
  v.elevationM = 400;
  terrain::Camera cam(v, {0, 0});
  mesh::TessellationParams tp;
  tp.facetsPerPixel = 4.0;
  mesh::TessellationPlan plan = mesh::PlanTessellation(s, cam, tp);
  const int maxLevel = 8;
  std::vector<render_gl::GlPatch> patches = render_gl::GlPatchesFromPlan(plan, maxLevel);
  ASSERT_FALSE(patches.empty());
  // Each patch's edge, keyed by its parameter-space segment, must have one level.
  std::map<std::tuple<long, long, long, long>, float> edges;
  size_t shared = 0, split = 0;
  auto key = [](double a0, double b0, double a1, double b1) {
    auto q = [](double t) { return std::lround(t * 1e6); };
    return std::make_tuple(q(a0), q(b0), q(a1), q(b1));
  };
  for (const render_gl::GlPatch& g : patches) {
    for (int k = 0; k < 4; ++k) EXPECT_LE(g.outer[k], maxLevel);
    EXPECT_LE(g.inner.x, maxLevel);
    EXPECT_LE(g.inner.y, maxLevel);
    if (g.rect.y - g.rect.x < 1.0f) ++split;
    double u0 = g.patch.x + g.rect.x, u1 = g.patch.x + g.rect.y;
    double v0 = g.patch.y + g.rect.z, v1 = g.patch.y + g.rect.w;
    const std::tuple<long, long, long, long> keys[4] = {key(u0, v0, u0, v1), key(u0, v0, u1, v0),
                                                        key(u1, v0, u1, v1), key(u0, v1, u1, v1)};
    for (int k = 0; k < 4; ++k) {
      auto [it, inserted] = edges.emplace(keys[k], g.outer[k]);
      if (!inserted) {
        ++shared;
        EXPECT_EQ(it->second, g.outer[k]);
      }
    }
  }
  EXPECT_GT(shared, patches.size());
  EXPECT_GT(split, 0u);  // the limit forced splits, so the splitting was exercised
}

}  // namespace
}  // namespace penrelief
