// From DEM to terrain model: grid choice, void filling, viewpoint checks, and
// the hard cases run through the whole mesh pipeline.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/error.h"
#include "render/mesh/mesh_metrics.h"
#include "render/mesh/raster.h"
#include "render/scene/pipeline.h"
#include "tests/support/test_util.h"

namespace penrelief {
namespace {

ErrorKind KindOf(const std::function<void()>& f, std::string* msg = nullptr) {
  try {
    f();
  } catch (const Error& e) {
    if (msg) *msg = e.what();
    return e.kind();
  }
  ADD_FAILURE() << "no error thrown";
  return ErrorKind::Usage;
}

// A scene over a synthetic DEM: 1 km square at 10 m pixels, UTM 12N, seen from its south edge.
scene::Scene SyntheticScene(const std::string& demPath) {
  return test::SceneOver(demPath, 20.0,
                         test::LookFrom({500500, 4000050, 500}, 0, -30, 60, {320, 200}));
}

// The synthetic scene's DEM flat at 300 m, written in `dir`; its path.
std::string FlatTiff(const test::ScratchDir& dir) {
  const std::string p = dir.File("flat.tif");
  test::WriteGeoTiffOf(p, 100, 100, 500000, 4001000, 10, 32612,
                       [](double, double) { return 300.0; });
  return p;
}

void CheckMeshSane(const scene::MeshJob& job) {
  const mesh::SurfaceMesh& m = job.mesh;
  ASSERT_GT(m.FacetCount(), 0u);
  for (size_t v = 0; v < m.VertexCount(); ++v) {
    ASSERT_TRUE(std::isfinite(m.positions[v].x) && std::isfinite(m.positions[v].y) &&
                std::isfinite(m.positions[v].z));
    ASSERT_NEAR(glm::length(glm::dvec3(m.normals[v])), 1.0, 1e-5);
    ASSERT_GT(m.normals[v].z, 0.0f);
  }
  for (const mesh::MeshEdge& e : m.edges) ASSERT_NE(e.v[0], e.v[1]);
}

TEST(VoidFill, MembraneFillReproducesAPlaneInsideAndCountsVoids) {
  terrain::ControlGrid g;
  g.nx = 30;
  g.ny = 20;
  g.spacing = 10;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) g.z.push_back(5.0 + 0.5 * i - 0.25 * j);
  terrain::ControlGrid holed = g;
  for (int j = 4; j < 15; ++j)
    for (int i = 6; i < 25; ++i) holed.at(i, j) = NAN;
  terrain::VoidFillReport r = terrain::FillVoids(holed);
  EXPECT_EQ(r.voidNodes, 11u * 19u);
  // Within the fill's stopping rule (1 mm of change per sweep; 5e-4 m here).
  for (size_t k = 0; k < g.z.size(); ++k) EXPECT_NEAR(holed.z[k], g.z[k], 1e-3);
}

// A void as large as N57E011's (a disc of 31k nodes) around a discrete
// harmonic function, x^2 - y^2 plus a tilt: the 4-neighbour membrane through its
// rim is the function itself, so the fill's error is measured, not estimated.
// The sweeps stop at 1 mm of change per sweep; the fill stays within a quarter
// of a metre of the exact membrane (SRTM heights are whole metres; 0.15 m here).
TEST(VoidFill, LargeVoidIsWithinAQuarterMetreOfTheExactMembrane) {
  terrain::ControlGrid g;
  g.nx = 260;
  g.ny = 240;
  g.spacing = 50;
  auto exact = [](int i, int j) {
    double x = i - 130.0, y = j - 120.0;
    return 300.0 + 0.01 * (x * x - y * y) + 0.4 * x - 0.2 * y;
  };
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) g.z.push_back(exact(i, j));
  size_t holes = 0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      if ((i - 130) * (i - 130) + (j - 120) * (j - 120) < 100 * 100) g.at(i, j) = NAN, ++holes;
  EXPECT_EQ(terrain::FillVoids(g).voidNodes, holes);
  double worst = 0.0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) worst = std::max(worst, std::abs(g.at(i, j) - exact(i, j)));
  EXPECT_LT(worst, 0.25);
  EXPECT_GT(worst, 0.0);  // the test can tell a converged fill from a loose one
  std::printf("largest fill error %.4g m over %zu void nodes\n", worst, holes);
}

TEST(VoidFill, FillsEdgeVoidsWithinTheDataRangeAndLeavesDataAlone) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> z(100, 900);
  terrain::ControlGrid g;
  g.nx = 41;
  g.ny = 37;
  g.spacing = 10;
  for (int k = 0; k < g.nx * g.ny; ++k) g.z.push_back(z(rng));
  terrain::ControlGrid holed = g;
  for (int j = 0; j < 12; ++j)
    for (int i = 0; i < 12 - j; ++i) holed.at(i, j) = NAN;  // a corner, as after reprojection
  terrain::FillVoids(holed);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      EXPECT_GE(holed.at(i, j), 100.0);  // harmonic: no new extrema
      EXPECT_LE(holed.at(i, j), 900.0);
      if (!(j < 12 && i < 12 - j)) {
        EXPECT_EQ(holed.at(i, j), g.at(i, j));
      }
    }
}

// With the nodes outside the surface marked, an interior void still gets the
// membrane (a plane is reproduced), while the outside corner is extended from
// the data: finite, and between the lowest and highest data node bordering it.
TEST(VoidFill, OutsideNodesAreExtendedFromTheDataAndInteriorVoidsStillGetTheMembrane) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> noise(-40, 40);
  terrain::ControlGrid g;
  g.nx = 50;
  g.ny = 40;
  g.spacing = 10;
  auto plane = [](int i, int j) { return 200.0 + 1.5 * i - 0.75 * j; };
  // A plane in the middle (around the interior void), noise elsewhere.
  auto inMiddle = [](int i, int j) { return i >= 20 && i < 40 && j >= 15 && j < 35; };
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) g.z.push_back(plane(i, j) + (inMiddle(i, j) ? 0.0 : noise(rng)));
  terrain::ControlGrid holed = g;
  std::vector<uint8_t> outside(g.z.size(), 0);
  auto isCorner = [](int i, int j) { return i + j < 16; };  // as after reprojection
  auto isHole = [](int i, int j) { return i >= 25 && i < 35 && j >= 20 && j < 30; };
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      if (isCorner(i, j)) holed.at(i, j) = NAN, outside[static_cast<size_t>(j) * g.nx + i] = 1;
      if (isHole(i, j)) holed.at(i, j) = NAN;
    }
  // The data nodes bordering the corner: those just beyond its diagonal.
  double rimLo = 1e9, rimHi = -1e9;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      if (i + j == 16) rimLo = std::min(rimLo, g.at(i, j)), rimHi = std::max(rimHi, g.at(i, j));

  terrain::VoidFillReport r = terrain::FillVoids(holed, outside);
  EXPECT_EQ(r.voidNodes, 136u + 100u);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      double z = holed.at(i, j);
      if (isCorner(i, j)) {
        ASSERT_TRUE(std::isfinite(z));
        EXPECT_GE(z, rimLo);
        EXPECT_LE(z, rimHi);
      } else if (isHole(i, j)) {
        EXPECT_NEAR(z, plane(i, j), 1e-3);  // the membrane's stopping rule, as above
      } else {
        EXPECT_EQ(z, g.at(i, j));
      }
    }
}

// BuildTerrain tests rows of nodes against the view's hull and the DEM's
// footprint through RowCrossings: it must agree with PointInPolygon exactly,
// at vertices' heights and on the crossings themselves included.
TEST(RowCrossings, AgreesWithPointInPolygonOnRandomPolygons) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  size_t inside = 0, tested = 0;
  for (int trial = 0; trial < 200; ++trial) {
    // A random star-shaped (so simple) polygon around the origin.
    const int n = 3 + static_cast<int>(unit(rng) * 60);
    std::vector<glm::dvec2> poly;
    for (int k = 0; k < n; ++k) {
      double a = 2.0 * std::numbers::pi * (k + 0.8 * unit(rng)) / n, r = 20.0 + 80.0 * unit(rng);
      poly.push_back({std::round(r * std::cos(a)), std::round(r * std::sin(a))});
    }
    for (int row = 0; row < 40; ++row) {
      // Integer heights hit vertices' heights, as the lattice does.
      double y = row < 20 ? poly[row % n].y : std::round(-110.0 + 220.0 * unit(rng));
      std::vector<double> xs = terrain::RowCrossings(poly, y);
      std::vector<double> probes = xs;
      for (int k = 0; k < 20; ++k) probes.push_back(-110.0 + 220.0 * unit(rng));
      for (const glm::dvec2& v : poly) probes.push_back(v.x);
      for (double x : probes) {
        ASSERT_EQ(terrain::InsideRow(xs, x), terrain::PointInPolygon(poly, {x, y}))
            << "trial " << trial;
        inside += terrain::PointInPolygon(poly, {x, y});
        ++tested;
      }
    }
  }
  EXPECT_GT(inside, tested / 4);  // both sides are exercised
  EXPECT_LT(inside, 3 * tested / 4);
}

TEST(GridSpan, AlignsToTheLatticeAndRefusesTooSmallGrids) {
  terrain::GridParams p;
  p.spacingM = 50;
  terrain::Box2 dem{{0, 0}, {10000, 10000}};
  terrain::GridSpan s = terrain::ChooseGridSpan({{1020, 2010}, {1490, 2600}}, dem, p);
  EXPECT_EQ(s.origin, glm::dvec2(1000, 2000));
  EXPECT_EQ(s.nx, 11);
  EXPECT_EQ(s.ny, 13);
  // The smallest grid that works is 4 x 4; 3 nodes along a side is refused by name.
  EXPECT_EQ(terrain::ChooseGridSpan({{0, 0}, {150, 150}}, dem, p).nx, 4);
  std::string msg;
  EXPECT_EQ(KindOf(
                [&] {
                  terrain::ChooseGridSpan({{0, 0}, {100, 400}}, dem, p);
                },
                &msg),
            ErrorKind::Usage);
  EXPECT_NE(msg.find("3 x 9 nodes"), std::string::npos) << msg;
  EXPECT_NE(msg.find("grid.spacing_m"), std::string::npos) << msg;
}

TEST(Terrain, SmallestControlGridBuildsAMesh) {
  test::ScratchDir dir;
  std::string p = dir.File("hill.tif");
  test::WriteGeoTiffOf(p, 100, 100, 500000, 4001000, 10, 32612, [](double x, double y) {
    return 100 + 0.01 * (x - 500000) + 0.01 * (y - 4000000);
  });
  scene::Scene s = SyntheticScene(p);
  s.grid.spacingM = 150;
  s.grid.extentCrs = terrain::Box2{{500250, 4000350}, {500700, 4000800}};
  scene::MeshJob job = scene::BuildMeshJob(s);
  EXPECT_EQ(job.terrain.grid.nx, 4);
  EXPECT_EQ(job.terrain.grid.ny, 4);
  CheckMeshSane(job);
}

TEST(Terrain, ViewpointOutsideTheDemOrBelowTheSurfaceIsRefused) {
  test::ScratchDir dir;
  const std::string p = FlatTiff(dir);
  scene::Scene s = SyntheticScene(p);
  s.view.eastingM = 400000;
  s.view.elevationM = 290;  // off the DEM and below its top: refused
  std::string msg;
  EXPECT_EQ(KindOf([&] { scene::BuildMeshJob(s); }, &msg), ErrorKind::Data);
  EXPECT_NE(msg.find("outside the DEM"), std::string::npos) << msg;
  EXPECT_NE(msg.find("view.elevation_m"), std::string::npos) << msg;
  s.view.elevationM = 310;  // off the DEM but above all of it: an overview from outside
  EXPECT_NO_THROW(scene::BuildMeshJob(s));
  s = SyntheticScene(p);
  s.view.elevationM = 250;
  EXPECT_EQ(KindOf([&] { scene::BuildMeshJob(s); }, &msg), ErrorKind::Data);
  EXPECT_NE(msg.find("below the terrain"), std::string::npos) << msg;
  // With exaggeration 2 the flat is at 600 m, above a 500 m eye.
  s = SyntheticScene(p);
  s.view.verticalExaggeration = 2;
  EXPECT_EQ(KindOf([&] { scene::BuildMeshJob(s); }), ErrorKind::Data);
}

TEST(Terrain, MostlyVoidViewIsRefusedAndSmallVoidsAreFilledAndReported) {
  test::ScratchDir dir;
  std::vector<float> v(100 * 100, 300.0f);
  for (int r = 0; r < 100; ++r)
    for (int c = 0; c < 100; ++c)
      if (r < 85) v[r * 100 + c] = -9999.0f;  // the north 85% is void
  std::string p = dir.File("voids.tif");
  test::WriteGeoTiff(p, 100, 100, 500000, 4001000, 10, 32612, v, -9999.0);
  scene::Scene s = SyntheticScene(p);
  std::string msg;
  EXPECT_EQ(KindOf([&] { scene::BuildMeshJob(s); }, &msg), ErrorKind::Data);
  EXPECT_NE(msg.find("void"), std::string::npos) << msg;
  for (int r = 0; r < 100; ++r)
    for (int c = 0; c < 100; ++c)
      v[r * 100 + c] = (r > 40 && r < 46 && c > 40 && c < 50) ? -9999.0f : 300.0f;
  std::string q = dir.File("hole.tif");
  test::WriteGeoTiff(q, 100, 100, 500000, 4001000, 10, 32612, v, -9999.0);
  scene::MeshJob job = scene::BuildMeshJob(SyntheticScene(q));
  EXPECT_GT(job.terrain.voids.voidNodes, 0u);
  ASSERT_FALSE(job.warnings.empty());
  EXPECT_NE(job.warnings[0].find("void"), std::string::npos);
  for (double z : job.terrain.grid.z) EXPECT_NEAR(z, 300.0, 1e-6);
}

TEST(Terrain, RealNodataOutsideABorderIsFilledAndReported) {
  // Luxembourg at 30": 46% of the raster is nodata outside the national border.
  scene::Scene s =
      test::SceneOver(test::SourcePath("data/lux_elev.tif"), 500,
                      test::LookFrom({293500, 5521000, 30000}, 0, -90, 70, {320, 200}));
  scene::MeshJob job = scene::BuildMeshJob(s);
  EXPECT_EQ(job.dem.epsg, 32632);
  EXPECT_GT(job.terrain.voids.voidNodes, 100u);
  EXPECT_LT(job.terrain.voidFractionInView, 0.5);
  ASSERT_FALSE(job.warnings.empty());
  EXPECT_NE(job.warnings[0].find("filled"), std::string::npos) << job.warnings[0];
  for (double z : job.terrain.grid.z) {
    EXPECT_GE(z, 141.0 - 1e-6);  // membrane interpolation makes no new extrema
    EXPECT_LE(z, 547.0 + 1e-6);
  }
  CheckMeshSane(job);
  // Refused when the visible part is mostly outside the border.
  s.grid.maxVoidFraction = 0.1;
  std::string msg;
  EXPECT_EQ(KindOf([&] { scene::BuildMeshJob(s); }, &msg), ErrorKind::Data);
  EXPECT_NE(msg.find("void"), std::string::npos) << msg;
}

TEST(Terrain, ViewThatSeesNoTerrainGivesAnEmptyMeshAndAWarning) {
  test::ScratchDir dir;
  const std::string p = FlatTiff(dir);
  scene::Scene s = SyntheticScene(p);
  s.view.altitudeDeg = 60;  // into the sky
  scene::MeshJob job = scene::BuildMeshJob(s);
  EXPECT_TRUE(job.mesh.Empty());
  ASSERT_FALSE(job.warnings.empty());
  EXPECT_NE(job.warnings[0].find("no terrain"), std::string::npos);
}

// The hard cases of the brief, each through ingest, surface and tessellation.
class HardCase : public ::testing::TestWithParam<const char*> {};

TEST_P(HardCase, BuildsAFiniteMeshWithinTheErrorBound) {
  test::ScratchDir dir;
  std::string p = dir.File("case.tif");
  std::string name = GetParam();
  std::function<double(double, double)> f;
  if (name == "constant") f = [](double, double) { return 300.0; };
  if (name == "spike")
    f = [](double x, double y) {
      return (std::abs(x - 500505) < 6 && std::abs(y - 4000505) < 6) ? 900.0 : 300.0;
    };
  if (name == "cliff") f = [](double x, double) { return x < 500500 ? 300.0 : 700.0; };
  if (name == "pit")
    f = [](double x, double y) {
      return 300.0 + 1e-4 * ((x - 500500) * (x - 500500) + (y - 4000500) * (y - 4000500));
    };
  test::WriteGeoTiffOf(p, 100, 100, 500000, 4001000, 10, 32612, f);
  scene::Scene s = SyntheticScene(p);
  s.view.elevationM = 1000;
  scene::MeshJob job = scene::BuildMeshJob(s);
  CheckMeshSane(job);
  if (name == "constant") {
    for (const glm::vec3& n : job.mesh.normals) EXPECT_NEAR(n.z, 1.0f, 1e-6f);
  }
  mesh::TessellationError err =
      mesh::MeasureTessellationError(job.mesh, *job.terrain.surface, job.camera);
  EXPECT_LT(err.maxPx, 0.5) << name;
}

INSTANTIATE_TEST_SUITE_P(Dems, HardCase, ::testing::Values("constant", "spike", "cliff", "pit"));

TEST(Terrain, CameraGrazingTheGroundAtAltitudeZero) {
  test::ScratchDir dir;
  std::string p = dir.File("hills.tif");
  test::WriteGeoTiffOf(p, 200, 200, 500000, 4002000, 10, 32612, [](double x, double y) {
    return 300.0 + 40.0 * std::sin((x - 500000) / 150.0) * std::cos((y - 4000000) / 210.0);
  });
  scene::Scene s = SyntheticScene(p);
  s.grid.spacingM = 30;
  s.view.eastingM = 501000;
  s.view.northingM = 4000400;
  s.view.fovDeg = 60;
  // Two metres above the modelled surface under the eye (probed looking down).
  s.view.elevationM = 600;
  s.view.altitudeDeg = -30;
  scene::MeshJob probe = scene::BuildMeshJob(s);
  ASSERT_GT(probe.terrain.groundUnderEyeM, 200.0);
  s.view.altitudeDeg = 0;
  s.view.elevationM = probe.terrain.groundUnderEyeM + 2.0;
  scene::MeshJob job = scene::BuildMeshJob(s);
  CheckMeshSane(job);
  mesh::DepthRaster r = mesh::RasterizeDepth(job.mesh, job.camera, 1);
  EXPECT_GT(mesh::CoveredPixels(r), 320u * 200u / 4);  // the ground fills the lower image
}

TEST(Terrain, CameraLookingStraightDown) {
  test::ScratchDir dir;
  std::string p = dir.File("hills.tif");
  test::WriteGeoTiffOf(p, 100, 100, 500000, 4001000, 10, 32612,
                       [](double x, double y) { return 300.0 + 20.0 * std::sin((x + y) / 80.0); });
  scene::Scene s = SyntheticScene(p);
  s.view.northingM = 4000500;
  s.view.elevationM = 1400;
  s.view.altitudeDeg = -90;
  s.view.fovDeg = 40;
  scene::MeshJob job = scene::BuildMeshJob(s);
  CheckMeshSane(job);
  mesh::DepthRaster r = mesh::RasterizeDepth(job.mesh, job.camera, 1);
  EXPECT_EQ(mesh::CoveredPixels(r), 320u * 200u);
  double perPixel = static_cast<double>(job.mesh.FacetCount()) / (320.0 * 200.0);
  EXPECT_GT(perPixel, 0.6);
  EXPECT_LT(perPixel, 2.0);
}

TEST(Terrain, UsgsDemInFeetBuildsAMeshInMetres) {
  scene::Scene s = test::SceneOver(test::SourcePath("data/sanfranciscos.dem"), 60,
                                   test::LookFrom({549600, 4165000, 1200}, 0, -25, 50, {320, 200}));
  scene::MeshJob job = scene::BuildMeshJob(s);
  CheckMeshSane(job);
  double zmax = 0;
  for (double z : job.terrain.grid.z) zmax = std::max(zmax, z);
  EXPECT_LE(zmax, 1314.0 * 0.3048 + 1e-6);  // 400.5 m, not 1314
  EXPECT_GT(zmax, 200.0);
}

}  // namespace
}  // namespace penrelief
