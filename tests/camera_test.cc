// The pinhole camera: the paper's angles, projection, frustum and page layout.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "render/terrain/camera.h"
#include "tests/support/test_util.h"

namespace penrelief {
namespace {

terrain::ViewParams View(double az, double alt, double fov = 18.0) {
  return test::LookFrom({1000.0, 2000.0, 500.0}, az, alt, fov, {1600, 1000});
}

TEST(Camera, AzimuthIsClockwiseFromNorthAndAltitudeAboveHorizon) {
  terrain::Camera north(View(0, 0), {0, 0});
  EXPECT_NEAR(north.forward().y, 1.0, 1e-12);
  terrain::Camera east(View(90, 0), {0, 0});
  EXPECT_NEAR(east.forward().x, 1.0, 1e-12);
  terrain::Camera up(View(295, 30), {0, 0});
  EXPECT_NEAR(up.forward().z, 0.5, 1e-12);
  terrain::Camera down(View(10, -90), {0, 0});
  EXPECT_NEAR(down.forward().z, -1.0, 1e-12);
  // Looking straight down stays well defined: screen up points along the azimuth.
  EXPECT_NEAR(down.up().x, std::sin(10 * std::numbers::pi / 180), 1e-12);
  EXPECT_NEAR(down.up().y, std::cos(10 * std::numbers::pi / 180), 1e-12);
}

TEST(Camera, ProjectsTheAxisToTheCentreAndTheFieldEdgesToTheImageEdges) {
  terrain::Camera c(View(295, 0), {1000.0, 2000.0});
  glm::dvec3 ahead = c.eye() + 5000.0 * c.forward();
  terrain::ScreenPoint s = c.Project(ahead);
  EXPECT_NEAR(s.px.x, 800.0, 1e-9);
  EXPECT_NEAR(s.px.y, 500.0, 1e-9);
  EXPECT_NEAR(s.depth, 5000.0, 1e-9);
  double half = 9.0 * std::numbers::pi / 180.0;
  glm::dvec3 rightEdge = c.eye() + 5000.0 * (c.forward() + std::tan(half) * c.right());
  EXPECT_NEAR(c.Project(rightEdge).px.x, 1600.0, 1e-6);
  glm::dvec3 above = c.eye() + 5000.0 * c.forward() + 100.0 * c.up();
  EXPECT_LT(c.Project(above).px.y, 500.0);  // up on the ground is up on screen
  EXPECT_NEAR(c.eye().x, 0.0, 1e-12);       // eye at the local origin
}

TEST(Camera, RayDirectionInvertsProjection) {
  terrain::Camera c(View(40, -25, 60), {0, 0});
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> x(0, 1600), y(0, 1000);
  for (int k = 0; k < 100; ++k) {
    glm::dvec2 px(x(rng), y(rng));
    terrain::ScreenPoint s = c.Project(c.eye() + 1234.0 * c.RayDirection(px));
    EXPECT_LT(glm::length(s.px - px), 1e-7);
  }
}

TEST(Camera, FrustumPlanesHoldExactlyWhatProjectsIntoTheImage) {
  terrain::Camera c(View(120, -10, 40), {0, 0});
  auto planes = c.FrustumPlanes();
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> d(-3000, 3000);
  for (int k = 0; k < 2000; ++k) {
    glm::dvec3 p = c.eye() + glm::dvec3(d(rng), d(rng), d(rng));
    bool inside = true;
    for (const terrain::Plane& pl : planes) inside &= pl.Distance(p) >= 0;
    terrain::ScreenPoint s = c.Project(p);
    bool projects =
        s.depth >= c.nearM() && s.px.x >= 0 && s.px.x <= 1600 && s.px.y >= 0 && s.px.y <= 1000;
    EXPECT_EQ(inside, projects);
  }
}

TEST(Camera, PageFitsTheImageCentred) {
  terrain::ViewParams v = View(0, 0);
  terrain::Camera onePointPerPixel(v, {0, 0});
  EXPECT_NEAR(onePointPerPixel.pageWidthMm(), 1600 * 25.4 / 72, 1e-9);
  v.pageWidthMm = 420;
  v.pageHeightMm = 297;
  terrain::Camera a3(v, {0, 0});
  EXPECT_NEAR(a3.mmPerPx(), 420.0 / 1600, 1e-12);
  glm::dvec2 centre = a3.PageFromScreen({800, 500});
  EXPECT_NEAR(centre.x, 210.0, 1e-9);
  EXPECT_NEAR(centre.y, 148.5, 1e-9);
}

TEST(Camera, ViewRegionOfALevelLookIsAWedgeClippedToTheBox) {
  terrain::Camera c(View(0, 0, 18), {1000, 2000});
  terrain::Box2 box{{-5000, -5000}, {5000, 20000}};
  terrain::ViewRegion r = terrain::ComputeViewRegion(c, 0.0, 600.0, box);
  ASSERT_FALSE(r.Empty());
  // The wedge opens northward from the eye and reaches the box's far edge.
  EXPECT_NEAR(r.box.max.y, 20000.0, 1e-6);
  EXPECT_GT(r.box.min.y, -1.0);
  double halfWidth = 20000.0 * std::tan(9 * std::numbers::pi / 180);
  EXPECT_NEAR(r.box.max.x, halfWidth, 1.0);
  // A camera looking up into the sky from above the slab sees no ground.
  terrain::Camera sky(View(0, 60, 18), {1000, 2000});
  EXPECT_TRUE(terrain::ComputeViewRegion(sky, 0.0, 400.0, box).Empty());
}

}  // namespace
}  // namespace penrelief
