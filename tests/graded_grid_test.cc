// The multi-resolution control net (issue 23): nodes graded by distance from
// the eye, a plane and a Gaussian hill through level boundaries (exactness,
// C1 measured numerically, height error against the single-level surface),
// the node budget, and a view near the ground at the data's resolution.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "render/mesh/mesh_metrics.h"
#include "render/scene/pipeline.h"
#include "render/terrain/graded_grid.h"
#include "render/terrain/terrain.h"
#include "tests/support/test_util.h"

namespace penrelief {
namespace {

using test::ScratchDir;

// A 20 km square of 5 m cells in UTM 33N, west and south edges at kX0 and kY0.
constexpr double kX0 = 500000.0, kY0 = 4000000.0, kCell = 5.0, kSide = 20000.0;
constexpr double kHillA = 400.0, kHillSigma = 1200.0;
const glm::dvec2 kHillAt(kX0 + 6000.0, kY0 + 9000.0);

double Plane(double x, double y) {
  return 200.0 + 0.02 * (x - kX0) - 0.01 * (y - kY0);
}

double Hill(double x, double y) {
  const double dx = x - kHillAt.x, dy = y - kHillAt.y;
  return 100.0 + kHillA * std::exp(-(dx * dx + dy * dy) / (2.0 * kHillSigma * kHillSigma));
}

// The hill, and a second one where the net is coarse.
constexpr double kFarA = 300.0, kFarSigma = 900.0;
const glm::dvec2 kFarAt(kX0 + 8000.0, kY0 + 16000.0);
double Hills(double x, double y) {
  const double dx = x - kFarAt.x, dy = y - kFarAt.y;
  return Hill(x, y) + kFarA * std::exp(-(dx * dx + dy * dy) / (2.0 * kFarSigma * kFarSigma));
}

std::string Dem(const ScratchDir& dir, const char* name, double (*f)(double, double)) {
  const std::string p = dir.File(name);
  const int n = static_cast<int>(kSide / kCell);
  test::WriteGeoTiffOf(p, n, n, kX0, kY0 + kSide, kCell, 32633, f);
  return p;
}

// From the south, 900 m up, looking north and a little down, at 800 x 500 px.
scene::Scene NorthFromTheSouth(const std::string& dem, int levels) {
  scene::Scene s;
  s.dem.path = dem;
  s.grid.spacingM = 10.0;
  s.grid.levels = levels;
  s.view = test::PageView({kX0 + 6000.0, kY0 + 1500.0, 900.0}, 0.0, -4.0, 50.0);
  s.view.widthPx = 800;
  s.view.heightPx = 500;
  return s;
}

// Where the column spacing changes: the x of each node whose steps either side differ.
std::vector<double> Boundaries(const std::vector<double>& nodes) {
  std::vector<double> out;
  for (size_t k = 1; k + 1 < nodes.size(); ++k)
    if (std::abs((nodes[k + 1] - nodes[k]) - (nodes[k] - nodes[k - 1])) > 1e-6)
      out.push_back(nodes[k]);
  return out;
}

// The surface height above a world point (x, y); NaN off the surface.
double HeightAt(const terrain::BSplineSurface& s, glm::dvec2 xy) {
  std::optional<glm::dvec2> uv = terrain::ParamsAtXY(s, xy);
  return uv ? s.Position(uv->x, uv->y).z : std::nan("");
}

// 5 m to 160 m in six levels, a node spacing about 2 px at focal length `focalPx`.
terrain::GradingRule FiveMetresInSixLevels(double focalPx) {
  terrain::GradingRule rule;
  rule.finestM = 5.0;
  rule.levels = 6;
  rule.nodePx = 2.0;
  rule.focalPx = focalPx;
  return rule;
}

TEST(GradedGrid, AnAxisIsFinestAtTheEyeAndAtMostDoublesOutwardOnItsLattice) {
  terrain::GradingRule rule = FiveMetresInSixLevels(250.0);
  const std::vector<double> xs =
      terrain::GradeAxis(-30000.0, 40000.0, -31000.0, 41000.0, 1234.0, 300.0, rule);
  ASSERT_GT(xs.size(), 10u);
  EXPECT_LE(xs.front(), -30000.0);
  EXPECT_GE(xs.back(), 40000.0);
  size_t eye = 0;
  for (size_t k = 0; k < xs.size(); ++k)
    if (std::abs(xs[k] - 1234.0) < std::abs(xs[eye] - 1234.0)) eye = k;
  EXPECT_DOUBLE_EQ(xs[eye + 1] - xs[eye], 5.0);
  int levels = 0;
  double last = 0.0, worstOver = 0.0;
  for (size_t k = eye; k + 1 < xs.size(); ++k) {
    const double step = xs[k + 1] - xs[k];
    const double m = step / 5.0;
    EXPECT_EQ(m, std::exp2(std::round(std::log2(m)))) << "a power of two at " << xs[k];
    EXPECT_LE(step, 160.0);  // 5 m x 2^5
    EXPECT_EQ(std::fmod(xs[k + 1], step), 0.0) << "on its lattice at " << xs[k + 1];
    if (k > eye) {
      EXPECT_LE(step, 2.0 * last) << "at " << xs[k];
    }
    // The power of two nearest what the distance asks for at the step's near
    // end, or finer: at most sqrt 2 times it.
    EXPECT_LE(step, std::sqrt(2.0) * rule.WantedAt(std::hypot(xs[k] - 1234.0, 300.0)) + 1e-9)
        << "at " << xs[k];
    worstOver = std::max(worstOver, step / rule.WantedAt(std::hypot(xs[k] - 1234.0, 300.0)));
    if (step != last) ++levels;
    last = step;
  }
  EXPECT_EQ(levels, 6);
  // Not vacuous: somewhere a step is coarser than asked (rounded up).
  EXPECT_GT(worstOver, 1.2);
}

TEST(GradedGrid, TheAxisEndsAtTheDataWithTheFarFieldsSpacingNotFinerSteps) {
  // The data ends at 19,990 m, off the 160 m lattice: the last nodes keep the
  // far field's spacing (finer steps there would make the far corners of the
  // grid fine on both axes, and the finest level be read over the whole grid).
  terrain::GradingRule rule = FiveMetresInSixLevels(250.0);
  const std::vector<double> xs =
      terrain::GradeAxis(-100.0, 25000.0, -100.0, 19990.0, 0.0, 300.0, rule);
  ASSERT_GT(xs.size(), 10u);
  EXPECT_LE(xs.back(), 19990.0);
  EXPECT_GT(xs.back(), 19990.0 - 160.0);
  for (size_t k = 1; k + 1 < xs.size(); ++k)
    if (xs[k] > 0.0) {
      EXPECT_GE(xs[k + 1] - xs[k], xs[k] - xs[k - 1]) << "a finer step outward at " << xs[k];
    }
}

TEST(GradedGrid, APlaneThroughLevelBoundariesIsExactAndItsSlopeContinuous) {
  ScratchDir dir;
  scene::Scene s = NorthFromTheSouth(Dem(dir, "plane.tif", Plane), 6);
  scene::MeshJob job = scene::BuildMeshJob(s);
  const terrain::ControlGrid& g = job.terrain.grid;
  ASSERT_TRUE(g.Graded());
  EXPECT_GE(job.terrain.levelsUsed, 3);
  const terrain::BSplineSurface& surface = *job.terrain.surface;
  const glm::dvec2 o = job.camera.originXY();
  const double ve = s.view.verticalExaggeration;
  std::vector<double> bx = Boundaries(g.ys);
  ASSERT_GE(bx.size(), 2u);
  for (double y : bx) {
    const double x = kX0 + 6000.0 + 37.0;
    for (double d : {-7.0, -0.5, 0.0, 0.5, 7.0}) {
      glm::dvec2 p(x, y + d);
      EXPECT_NEAR(HeightAt(surface, p - o), Plane(p.x, p.y) * ve, 1e-3) << "y " << p.y;
    }
    // dz/dy by differences of 0.1 m, just south and just north of the boundary.
    const double h = 0.1;
    auto slope = [&](double y0) {
      return (HeightAt(surface, glm::dvec2(x, y0 + h) - o) -
              HeightAt(surface, glm::dvec2(x, y0) - o)) /
             h;
    };
    EXPECT_NEAR(slope(y - 2 * h), -0.01 * ve, 1e-4);
    EXPECT_NEAR(slope(y + h), -0.01 * ve, 1e-4);
  }
}

// The largest jump of dz/dy, by differences of h, between either side of y = b along x.
double SlopeJump(const terrain::BSplineSurface& s, glm::dvec2 o, double x, double b, double h) {
  auto z = [&](double y) { return HeightAt(s, glm::dvec2(x, y) - o); };
  const double south = (z(b - h) - z(b - 2 * h)) / h, north = (z(b + 2 * h) - z(b + h)) / h;
  return std::abs(north - south);
}

TEST(GradedGrid, AGaussianHillIsC1AcrossLevelBoundaries) {
  ScratchDir dir;
  scene::Scene s = NorthFromTheSouth(Dem(dir, "hill.tif", Hill), 6);
  scene::MeshJob job = scene::BuildMeshJob(s);
  const terrain::ControlGrid& g = job.terrain.grid;
  const terrain::BSplineSurface& surface = *job.terrain.surface;
  const glm::dvec2 o = job.camera.originXY();
  int checked = 0;
  for (double b : Boundaries(g.ys)) {
    if (std::abs(b - kHillAt.y) > 3 * kHillSigma) continue;  // on the hill's flanks
    for (double x : {kHillAt.x - 900.0, kHillAt.x + 350.0}) {
      // A jump in slope would stay as the differences shrink; C1 makes it shrink with them.
      const double coarse = SlopeJump(surface, o, x, b, 1.0);
      const double fine = SlopeJump(surface, o, x, b, 0.01);
      EXPECT_LT(fine, 0.03 * coarse + 1e-7) << "boundary at y " << b << ", x " << x;
      EXPECT_LT(fine, 1e-4) << "boundary at y " << b << ", x " << x;
      ++checked;
    }
  }
  EXPECT_GE(checked, 2);
}

TEST(GradedGrid, TheHillsHeightsAreTheSingleLevelSurfacesNearTheEyeAndCloseBeyond) {
  ScratchDir dir;
  const std::string dem = Dem(dir, "hills.tif", Hills);
  scene::Scene coarse = NorthFromTheSouth(dem, 6);
  coarse.grid.nodePx = 8.0;  // so the far hill lies where nodes are 40 to 160 m apart
  scene::MeshJob graded = scene::BuildMeshJob(coarse);
  scene::Scene uniform = NorthFromTheSouth(dem, 1);
  uniform.grid.maxNodes = 8'000'000;  // all of it at 10 m
  scene::MeshJob single = scene::BuildMeshJob(uniform);
  const terrain::ControlGrid& g = graded.terrain.grid;
  ASSERT_FALSE(single.terrain.grid.Graded());
  ASSERT_EQ(single.terrain.grid.spacing, 10.0);
  EXPECT_GE(graded.terrain.levelsUsed, 4);
  const glm::dvec2 o = graded.camera.originXY();
  const terrain::Camera& cam = graded.camera;
  // Where both nets share every node of a 4 x 4 neighbourhood the surfaces
  // are the same (to GDAL's warp over different windows). Beyond, a node's
  // height is the hills smoothed at up to the coarser of its two levels, h,
  // and the B-spline smooths them over its own spacing (at most h): each is a
  // variance of at most h^2 / 3 per axis, so the surfaces differ by at most
  // the hills' curvature (A / sigma^2) times h^2, and on screen by less than
  // the tessellation's error bound.
  const terrain::GradingRule rule = terrain::GradingFor(cam, 10.0, 6, graded.terrain.nodePx, 500.0);
  double nearWorst = 0.0, worstPx = 0.0, worstOverBound = 0.0;
  const double curvature =
      std::max(kHillA / (kHillSigma * kHillSigma), kFarA / (kFarSigma * kFarSigma));
  for (double y = g.NodeY(2); y < g.NodeY(g.ny - 3); y += 37.0)
    for (double x = kHillAt.x - 3000.0; x < kFarAt.x + 3000.0; x += 53.0) {
      const glm::dvec2 p = glm::dvec2(x, y) - o;
      const double a = HeightAt(*graded.terrain.surface, p);
      const double b = HeightAt(*single.terrain.surface, p);
      ASSERT_TRUE(std::isfinite(a) && std::isfinite(b)) << x << " " << y;
      const glm::ivec2 n = g.NearestNode({x, y});
      const int i = std::clamp(n.x, 2, g.nx - 3), j = std::clamp(n.y, 2, g.ny - 3);
      double spans = 0.0;
      for (int d = -2; d <= 1; ++d)
        spans = std::max(
            {spans, g.NodeX(i + d + 1) - g.NodeX(i + d), g.NodeY(j + d + 1) - g.NodeY(j + d)});
      if (spans == 10.0 && rule.Wanted({x, y}) == 10.0)
        nearWorst = std::max(nearWorst, std::abs(a - b));
      const double h = 2.0 * rule.SpacingOf(rule.LevelOf(rule.Wanted({x, y})));
      worstOverBound = std::max(worstOverBound, std::abs(a - b) / (curvature * h * h));
      worstPx = std::max(worstPx, std::abs(a - b) * cam.PxPerMetre(cam.Depth(glm::dvec3(p, b))));
    }
  EXPECT_LT(nearWorst, 1e-4);
  EXPECT_LT(worstOverBound, 1.0);
  EXPECT_LT(worstPx, 0.5);
}

TEST(GradedGrid, TheNodeBudgetRaisesTheNodeSizeBeforeTheFinestSpacing) {
  terrain::GradingRule rule = FiveMetresInSixLevels(2000.0);
  rule.eyeCrs = {1000.0, 1000.0, 300.0};
  const terrain::Box2 box{{0.0, 0.0}, {60000.0, 100000.0}};
  terrain::GradedSpan roomy = terrain::ChooseGradedSpan(box, box, rule, 64'000'000);
  EXPECT_EQ(roomy.nodesAsked, 0.0);
  EXPECT_EQ(roomy.rule.nodePx, 2.0);
  const double all = static_cast<double>(roomy.xs.size()) * roomy.ys.size();
  terrain::GradedSpan tight = terrain::ChooseGradedSpan(box, box, rule, static_cast<int>(all / 4));
  EXPECT_EQ(tight.nodesAsked, all);
  EXPECT_GT(tight.rule.nodePx, 2.0);
  EXPECT_EQ(tight.rule.finestM, 5.0);
  EXPECT_LE(static_cast<double>(tight.xs.size()) * tight.ys.size(), all / 4);
  EXPECT_DOUBLE_EQ(tight.xs[1] - tight.xs[0], 5.0);  // the eye's column is still at 5 m
  terrain::GradedSpan starved = terrain::ChooseGradedSpan(box, box, rule, 20'000);
  EXPECT_GT(starved.rule.finestM, 5.0);
  EXPECT_LE(static_cast<double>(starved.xs.size()) * starved.ys.size(), 20'000);
}

TEST(GradedGrid, AViewNearTheGroundHasTheDatasResolutionNearTheEye) {
  ScratchDir dir;
  scene::Scene s = NorthFromTheSouth(Dem(dir, "hill.tif", Hill), 6);
  s.grid.spacingM = 5.0;
  s.view.elevationM = 100.0 + 300.0;  // 300 m over the plain
  s.view.altitudeDeg = -3.0;
  scene::MeshJob job = scene::BuildMeshJob(s);
  const terrain::ControlGrid& g = job.terrain.grid;
  const glm::ivec2 eye = g.NearestNode({s.view.eastingM, s.view.northingM});
  EXPECT_DOUBLE_EQ(g.NodeX(eye.x + 1) - g.NodeX(eye.x), 5.0);
  EXPECT_DOUBLE_EQ(g.NodeY(eye.y + 1) - g.NodeY(eye.y), 5.0);
  const mesh::ViewMeasure m = mesh::MeasureMeshInView(job.mesh, &*job.terrain.surface, job.camera);
  EXPECT_LE(m.seenError.maxPx, 0.5);
  // The data's resolution is read only near the eye, not over the grid's
  // extent: the far edges keep the far field's spacing.
  const double gridCells =
      (g.NodeX(g.nx - 1) - g.NodeX(0)) * (g.NodeY(g.ny - 1) - g.NodeY(0)) / (kCell * kCell);
  ASSERT_FALSE(job.terrain.levelReads.empty());
  std::printf("finest level read %zu source cells of %.0f under the grid\n",
              job.terrain.levelReads.front().cellsRead, gridCells);
  EXPECT_LT(static_cast<double>(job.terrain.levelReads.front().cellsRead), 0.2 * gridCells);
}

}  // namespace
}  // namespace penrelief
