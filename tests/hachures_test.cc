// Hachures on analytic surfaces: a cone (radial fall lines), a tilted plane
// seen square on (parallel lines at the separation of its tone), a saddle, a
// pit and a plateau ending in a cliff (no NaN, nothing on the flat, every
// line ends), and a hill behind a hill (hidden hachures stay hidden).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.h"
#include "render/lines/fall_lines.h"
#include "render/lines/hachure_stage.h"
#include "render/lines/line_ends.h"
#include "render/lines/stroke_io.h"
#include "render/scene/pipeline.h"
#include "render/scene/scene.h"
#include "render/terrain/terrain.h"
#include "tests/support/terrain_fixtures.h"
#include "tests/support/test_util.h"

namespace penrelief {
namespace {

lines::HachureParams Pen() {
  lines::HachureParams h;
  h.method = lines::DrawMethod::Hachures;
  h.penWidthMm = 0.3;
  return h;
}

lines::StrokeDrawing Hachures(const terrain::BSplineSurface& s, const terrain::Camera& cam,
                              const lines::StyleParams& style, const lines::HachureParams& h) {
  mesh::TessellationParams tp;
  tp.facetsPerPixel = 1.0;
  mesh::SurfaceMesh mesh = mesh::Tessellate(s, cam, tp);
  return lines::DrawHachureStrokes(s, mesh, cam, style, h, {});
}

double AngleDeg(glm::dvec2 a, glm::dvec2 b) {
  double c = glm::dot(a, b) / (glm::length(a) * glm::length(b));
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / std::numbers::pi;
}

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
}

// Where form lines cross page row `row` (mm), sorted; each crossing segment is `widthMm` wide.
std::vector<double> RowCrossings(const lines::StrokeSet& set, double row, double widthMm) {
  std::vector<double> xs;
  for (const lines::StrokeSet::Stroke& st : set.strokes) {
    if (st.cls != lines::StrokeClass::FormLine) continue;
    for (uint32_t i = st.first; i + 1 < st.first + st.count; ++i) {
      glm::dvec2 a = set.page[i], b = set.page[i + 1];
      if ((a.y - row) * (b.y - row) > 0 || a.y == b.y) continue;
      xs.push_back(a.x + (row - a.y) / (b.y - a.y) * (b.x - a.x));
      EXPECT_NEAR(set.widthPt[i] * terrain::kMmPerPt, widthMm, 1e-4);
    }
  }
  std::sort(xs.begin(), xs.end());
  return xs;
}

TEST(Hachures, ConeGivesRadialLinesAlongTheExactFallLine) {
  auto cone = [](double x, double y) { return 900.0 - 0.5 * std::hypot(x - 1000, y - 1000); };
  terrain::BSplineSurface s = test::SurfaceOf(41, 41, 50.0, cone);
  terrain::Camera cam(test::PageView({1000, 1000, 6000}, 0, -90, 30), {0, 0});
  lines::StrokeDrawing d = Hachures(s, cam, {}, Pen());
  ASSERT_GT(d.hachures.lines, 50u);
  std::vector<double> radial, exact;
  for (const lines::StrokeSet::Stroke& st : d.visible.strokes) {
    if (st.cls != lines::StrokeClass::FormLine) continue;
    for (uint32_t i = st.first; i + 1 < st.first + st.count; ++i) {
      glm::dvec3 a = d.visible.world[i], b = d.visible.world[i + 1];
      glm::dvec2 dir(b - a);
      if (glm::length(dir) < 1e-3) continue;
      glm::dvec2 mid = 0.5 * (glm::dvec2(a) + glm::dvec2(b));
      double r = glm::distance(mid, glm::dvec2(1000, 1000));
      if (r < 250 || r > 850) continue;
      // Chords run downhill (or uphill, on the half traced from the seed up).
      double toCentre = AngleDeg(dir, glm::dvec2(1000, 1000) - mid);
      radial.push_back(std::min(toCentre, 180.0 - toCentre));
      std::optional<glm::dvec2> uv = lines::FastParamsAtXY(s, mid);
      ASSERT_TRUE(uv);
      glm::dvec2 fall = -lines::SampleFall(s, *uv).gradient;
      double e = AngleDeg(dir, fall);
      exact.push_back(std::min(e, 180.0 - e));
    }
  }
  ASSERT_GT(radial.size(), 1000u);
  // The B-spline rounds the cone a little between nodes; its own fall line is met exactly.
  EXPECT_LT(Quantile(radial, 0.5), 1.0);
  EXPECT_LT(Quantile(radial, 0.9), 2.5);
  EXPECT_LT(Quantile(exact, 0.5), 0.05);
  EXPECT_LT(Quantile(exact, 0.99), 0.5);
}

TEST(Hachures, TiltedPlaneSeenSquareOnGivesParallelLinesAtTheSeparationOfItsTone) {
  const double slope = 0.4;
  auto plane = [&](double x, double) { return 200.0 + slope * x; };
  terrain::BSplineSurface s = test::SurfaceOf(41, 41, 50.0, plane);
  // Looking along the plane's normal, the page is a similarity of the plane.
  const double altitude = -(90.0 - std::atan(slope) * 180.0 / std::numbers::pi);
  glm::dvec3 n = glm::normalize(glm::dvec3(-slope, 0, 1));
  glm::dvec3 centre(1000, 1000, 200 + slope * 1000);
  terrain::Camera cam(test::PageView(centre + 4000.0 * n, 90, altitude, 20), {0, 0});
  lines::StyleParams style;
  style.lightAzimuthDeg = 180;  // the plane faces west; this gives a middle tone
  for (lines::ToneMode mode : {lines::ToneMode::Spacing, lines::ToneMode::Both}) {
    SCOPED_TRACE(static_cast<int>(mode));
    lines::HachureParams h = Pen();
    h.tone = mode;
    double tone = lines::HachureTone(
        n, mesh::LightVector(style.lightAzimuthDeg, style.lightAltitudeDeg), style);
    ASSERT_GT(tone, 0.2);
    ASSERT_LT(tone, 0.8);
    lines::ToneLayout layout = lines::LayoutForTone(lines::CeiledTone(tone, h), style, h);
    lines::StrokeDrawing d = Hachures(s, cam, style, h);
    ASSERT_GT(d.hachures.lines, 20u);
    // Lines run along the fall line, which is page-vertical here; they cross
    // each page row once, d_sep apart.
    for (double row : {30.0, 60.0, 90.0}) {
      std::vector<double> xs = RowCrossings(d.visible, row, layout.widthMm);
      std::vector<double> gaps;
      for (size_t i = 1; i < xs.size(); ++i) gaps.push_back(xs[i] - xs[i - 1]);
      ASSERT_GT(gaps.size(), 20u);
      EXPECT_NEAR(Quantile(gaps, 0.5), layout.sepMm, 0.005 * layout.sepMm);
      EXPECT_NEAR(Quantile(gaps, 0.1), layout.sepMm, 0.02 * layout.sepMm);
      EXPECT_NEAR(Quantile(gaps, 0.9), layout.sepMm, 0.02 * layout.sepMm);
    }
    // Straight down the slope (east-west on the ground), every segment.
    for (const lines::StrokeSet::Stroke& st : d.visible.strokes)
      for (uint32_t i = st.first; i + 1 < st.first + st.count; ++i)
        if (st.cls == lines::StrokeClass::FormLine) {
          glm::dvec2 dir(d.visible.world[i + 1] - d.visible.world[i]);
          EXPECT_LT(std::abs(dir.y), 1e-6 * glm::length(dir) + 1e-9);
        }
  }
}

// Every coordinate finite and every line bounded, on a surface of flats and critical points.
void ExpectSane(const lines::StrokeDrawing& d) {
  for (size_t i = 0; i < d.visible.world.size(); ++i) {
    ASSERT_TRUE(std::isfinite(d.visible.world[i].x) && std::isfinite(d.visible.world[i].y) &&
                std::isfinite(d.visible.world[i].z));
    ASSERT_TRUE(std::isfinite(d.visible.page[i].x) && std::isfinite(d.visible.page[i].y));
    ASSERT_TRUE(std::isfinite(d.visible.widthPt[i]));
  }
  // No line runs on forever: the page holds at most a few times its area in ink.
  EXPECT_LT(d.hachures.lengthMm, 5.0 * 160 * 120 / 0.3);
}

TEST(Hachures, SaddlePitAndPlateauGiveNoNanNoLineOnTheFlatAndNoEndlessLine) {
  terrain::Camera above(test::PageView({1000, -400, 2600}, 0, -50, 40), {0, 0});
  auto saddle = [](double x, double y) {
    return 400.0 + ((x - 1000) * (x - 1000) - (y - 1000) * (y - 1000)) / 4000.0;
  };
  auto pit = [](double x, double y) {
    return 200.0 + ((x - 1000) * (x - 1000) + (y - 1000) * (y - 1000)) / 3000.0;
  };
  for (auto f : {std::function<double(double, double)>(saddle),
                 std::function<double(double, double)>(pit)}) {
    terrain::BSplineSurface s = test::SurfaceOf(41, 41, 50.0, f);
    lines::StrokeDrawing d = Hachures(s, above, {}, Pen());
    EXPECT_GT(d.hachures.lines, 20u);
    ExpectSane(d);
  }
  // A plateau at 300 m west of x = 1000, a cliff (slope 2) east of it.
  auto plateau = [](double x, double) {
    return x < 1000 ? 300.0 : std::max(0.0, 300 - 2 * (x - 1000));
  };
  terrain::BSplineSurface s = test::SurfaceOf(41, 41, 50.0, plateau);
  terrain::Camera east(test::PageView({2600, 1000, 1200}, 270, -25, 50), {0, 0});
  lines::StrokeDrawing d = Hachures(s, east, {}, Pen());
  ExpectSane(d);
  ASSERT_GT(d.hachures.lines, 20u);
  size_t onCliff = 0;
  for (size_t i = 0; i < d.visible.world.size(); ++i) {
    const glm::dvec3& p = d.visible.world[i];
    // Control points are level west of x = 950, so the spline is exactly flat west of 900.
    EXPECT_GE(p.x, 900.0) << "a hachure on the flat plateau";
    onCliff += p.x > 1000 && p.x < 1140;
  }
  EXPECT_GT(onCliff, 100u);
}

TEST(Hachures, HillBehindAHillHidesTheHachuresBehindTheNearHill) {
  auto nearHill = [](double x, double y) { return test::Gauss(x, y, 1000, 1250, 200, 200); };
  auto farHill = [](double x, double y) { return test::Gauss(x, y, 2600, 1250, 600, 300); };
  auto both = [&](double x, double y) { return nearHill(x, y) + farHill(x, y); };
  terrain::Camera cam(test::PageView({-500, 1250, 150}, 90, 0, 40), {0, 0});
  terrain::BSplineSurface s = test::SurfaceOf(141, 101, 25.0, both);
  terrain::BSplineSurface far = test::SurfaceOf(141, 101, 25.0, farHill);
  lines::StrokeDrawing d = Hachures(s, cam, {}, Pen());
  lines::StrokeDrawing alone = Hachures(far, cam, {}, Pen());

  // A point is hidden when the ray from the eye meets the surface before it.
  // The mask passes points within one of its samples (half a pixel) of an
  // outline, so the test looks from a pixel higher.
  auto hidden = [&](const glm::dvec3& p) { return test::HiddenByTerrain(s, cam, p, 1.0, 30, 2); };
  size_t farSeen = 0;
  for (size_t i = 0; i < d.visible.world.size(); i += 7) {
    const glm::dvec3& p = d.visible.world[i];
    if (p.z < 30) continue;  // the plain, seen at grazing angles
    EXPECT_FALSE(hidden(p)) << "a hachure point behind the near hill at " << p.x << ", " << p.y;
    farSeen += p.x > 2000;
  }
  EXPECT_GT(farSeen, 100u);
  // Not vacuous: alone, the far hill has hachures where the near hill now stands.
  size_t wouldBeHidden = 0;
  for (size_t i = 0; i < alone.visible.world.size(); i += 7)
    wouldBeHidden += hidden(alone.visible.world[i]);
  EXPECT_GT(wouldBeHidden, 100u);
}

TEST(Hachures, NadirOrthographicPageToCrsAffineHoldsToAMicrometre) {
  auto hills = [](double x, double y) {
    return 300.0 + 150.0 * std::sin(x / 300.0) * std::cos(y / 250.0);
  };
  terrain::BSplineSurface s = test::SurfaceOf(41, 41, 50.0, hills);
  const glm::dvec2 origin(512000.0, 4120000.0);  // UTM-sized coordinates
  for (double azimuth : {0.0, 30.0}) {
    SCOPED_TRACE(azimuth);
    terrain::ViewParams v =
        test::PageView({origin.x + 1000, origin.y + 1000, 3000}, azimuth, -90, 20);
    v.orthographic = true;
    v.mapScale = 25000;
    v.pageWidthMm = 60;  // 1500 m at 1:25,000
    v.pageHeightMm = 45;
    terrain::Camera cam(v, origin);
    std::optional<terrain::PageFromCrs> affine = cam.PageFromCrsAffine();
    ASSERT_TRUE(affine);
    EXPECT_NEAR(std::hypot(affine->a, affine->b), 1000.0 / 25000, 1e-15);
    lines::StrokeDrawing d = Hachures(s, cam, {}, Pen());
    ASSERT_GT(d.visible.world.size(), 1000u);
    double worst = 0.0;
    for (size_t i = 0; i < d.visible.world.size(); ++i) {
      glm::dvec2 crs = origin + glm::dvec2(d.visible.world[i]);
      glm::dvec2 mm = affine->Apply(crs);
      worst = std::max(worst, glm::distance(mm, d.visible.page[i]) * 25000 / 1000);
    }
    EXPECT_LT(worst, 1e-6) << "metres on the ground";
    if (azimuth == 0.0) {
      // North up: page x is easting / 25 from the centre, y southing / 25.
      glm::dvec2 mm = affine->Apply(origin + glm::dvec2(1250, 800));
      EXPECT_NEAR(mm.x, 30.0 + 250.0 / 25.0, 1e-9);
      EXPECT_NEAR(mm.y, 22.5 + 200.0 / 25.0, 1e-9);
    }
  }
  // Perspective and oblique views have no such affine.
  EXPECT_FALSE(
      terrain::Camera(test::PageView({1000, 1000, 3000}, 0, -90, 20), {0, 0}).PageFromCrsAffine());
}

TEST(Hachures, ToneImageOfAPlaneIsItsToneWithSkyTransparent) {
  auto plane = [](double x, double) { return 200.0 + 0.4 * x; };
  terrain::BSplineSurface s = test::SurfaceOf(41, 41, 50.0, plane);
  // A level view from the west: the plane fills the lower image, sky above.
  terrain::Camera cam(test::PageView({-800, 1000, 700}, 90, 10, 40), {0, 0});
  lines::StyleParams style;
  lines::HachureParams h = Pen();
  mesh::TessellationParams tp;
  mesh::SurfaceMesh mesh = mesh::Tessellate(s, cam, tp);
  Image tone = lines::TargetTone(s, mesh, cam, style, h, {});
  ASSERT_EQ(tone.channels, 2);
  glm::dvec3 n = glm::normalize(glm::dvec3(-0.4, 0, 1));
  double t = lines::CeiledTone(
      lines::HachureTone(n, mesh::LightVector(style.lightAzimuthDeg, style.lightAltitudeDeg),
                         style),
      h);
  const uint8_t expected = static_cast<uint8_t>(std::lround(255 * (1 - t)));
  size_t ground = 0, sky = 0;
  for (int y = 0; y < tone.height; ++y)
    for (int x = 0; x < tone.width; ++x) {
      const uint8_t* p = tone.at(x, y);
      if (p[1] == 0) {
        ++sky;
        EXPECT_EQ(p[0], 255);
      } else {
        ++ground;
        EXPECT_NEAR(p[0], expected, 1) << x << ", " << y;
      }
    }
  EXPECT_GT(ground, 10000u);
  EXPECT_GT(sky, 10000u);
}

TEST(Hachures, ToneImageOfASheetSeenFromBelowItsEdgeIsNotTerrain) {
  // A plane falling east, seen from beyond its east edge and below it: the
  // view sees only the sheet's underside, where no slope faces the eye.
  auto plane = [](double x, double) { return 1000.0 - 0.4 * x; };
  terrain::BSplineSurface s = test::SurfaceOf(41, 41, 50.0, plane);
  terrain::Camera cam(test::PageView({2600, 1000, -300}, 270, 33, 40), {0, 0});
  lines::StyleParams style;
  lines::HachureParams h = Pen();
  mesh::TessellationParams tp;
  mesh::SurfaceMesh mesh = mesh::Tessellate(s, cam, tp);
  Image tone = lines::TargetTone(s, mesh, cam, style, h, {});
  size_t seen = 0;
  for (int y = 0; y < tone.height; ++y)
    for (int x = 0; x < tone.width; ++x) seen += tone.at(x, y)[1] != 0;
  EXPECT_EQ(seen, 0u);
}

TEST(Hachures, SceneKeysAreValidated) {
  const std::string base =
      "[dem]\npath = \"x.tif\"\n[view]\neasting_m = 0\nnorthing_m = 0\n"
      "elevation_m = 100\n";
  scene::Scene s = scene::ParseScene(base +
                                         "[style]\nmethod = \"hachures\"\ntone = \"both\"\n"
                                         "pen_width_mm = 0.5\nhachure_length_mm = 3\n",
                                     "s.toml");
  EXPECT_EQ(s.hachures.method, lines::DrawMethod::Hachures);
  EXPECT_EQ(s.hachures.tone, lines::ToneMode::Both);
  EXPECT_EQ(s.hachures.penWidthMm, 0.5);
  EXPECT_EQ(s.hachures.strokeLengthMm, 3.0);
  EXPECT_FALSE(s.facetsPerPixelGiven);
  EXPECT_EQ(scene::ParseScene(base, "s.toml").hachures.method, lines::DrawMethod::Drainage);
  for (const std::string bad :
       {"[style]\nmethod = \"stipple\"\n", "[style]\ntone = \"dots\"\n",
        "[style]\npen_width_mm = 0\n", "[view]\nprojection = \"fisheye\"\n"})
    test::ExpectSceneRefused(base + bad);
}

TEST(Hachures, StaggeredShortStrokesKeepTheirLengthOnTheLine) {
  auto cone = [](double x, double y) { return 900.0 - 0.5 * std::hypot(x - 1000, y - 1000); };
  terrain::BSplineSurface s = test::SurfaceOf(41, 41, 50.0, cone);
  terrain::Camera cam(test::PageView({1000, 1000, 6000}, 0, -90, 30), {0, 0});
  lines::HachureParams h = Pen();
  lines::StrokeDrawing whole = Hachures(s, cam, {}, h);
  h.strokeLengthMm = 2.0;
  lines::StrokeDrawing dashed = Hachures(s, cam, {}, h);
  std::array<double, lines::kStrokeClassCount> a = lines::PageLengthMm(whole.visible),
                                               b = lines::PageLengthMm(dashed.visible);
  int fl = static_cast<int>(lines::StrokeClass::FormLine);
  // Dashes of 2 mm with 1 mm gaps keep about two thirds of the line.
  EXPECT_NEAR(b[fl] / a[fl], 2.0 / 3.0, 0.05);
  EXPECT_GT(dashed.visible.strokes.size(), 2 * whole.visible.strokes.size());
  for (const lines::StrokeSet::Stroke& st : dashed.visible.strokes) {
    if (st.cls != lines::StrokeClass::FormLine) continue;
    double len = 0;
    for (uint32_t i = st.first; i + 1 < st.first + st.count; ++i)
      len += glm::distance(dashed.visible.page[i], dashed.visible.page[i + 1]);
    EXPECT_LE(len, 2.0 + 1e-6);
  }
}

}  // namespace
}  // namespace penrelief

namespace penrelief {
namespace {

// A uniform slope seen in perspective from below it: its fall lines converge
// up the page, so lines must end as they crowd, and with dashes each line
// has ends all along it.
lines::StrokeDrawing ConvergingSlope(const lines::HachureParams& h) {
  auto plane = [](double x, double) { return 200.0 + 0.6 * x; };
  terrain::BSplineSurface s = test::SurfaceOf(61, 61, 50.0, plane);
  terrain::Camera cam(test::PageView({-1500, 1500, 400}, 90, 12, 50), {0, 0});
  lines::StyleParams style;
  style.lightAzimuthDeg = 180;
  return Hachures(s, cam, style, h);
}

TEST(Hachures, TheInkOnAConvergingSlopeFollowsItsToneOverFiveMillimetreSquares) {
  // The slope's tone is one value; Jobard and Lefer's lines alone stand
  // between d_sep and 2 d_sep apart where they converge and part, and the
  // fit to the tone evens the ink out (root-mean-square relative error over
  // 5 mm squares 0.180 without it, 0.152 with).
  auto plane = [](double x, double) { return 200.0 + 0.6 * x; };
  terrain::BSplineSurface s = test::SurfaceOf(61, 61, 50.0, plane);
  terrain::Camera cam(test::PageView({-1500, 1500, 400}, 90, 12, 50), {0, 0});
  lines::StyleParams style;
  style.lightAzimuthDeg = 180;
  const lines::HachureParams h = Pen();
  lines::StrokeDrawing d = Hachures(s, cam, style, h);
  mesh::TessellationParams tp;
  mesh::SurfaceMesh mesh = mesh::Tessellate(s, cam, tp);
  const Image tone = lines::TargetTone(s, mesh, cam, style, h, {});
  const double pxPerMm = 10.0;
  std::vector<float> ink =
      lines::InkCover(d.visible, 1u << static_cast<unsigned>(lines::StrokeClass::FormLine),
                      static_cast<int>(std::ceil(cam.pageWidthMm() * pxPerMm)),
                      static_cast<int>(std::ceil(cam.pageHeightMm() * pxPerMm)), pxPerMm);
  const int inkW = static_cast<int>(std::ceil(cam.pageWidthMm() * pxPerMm));
  const double block = 5.0;  // mm
  double sum2 = 0.0;
  int blocks = 0;
  for (double y0 = 0.0; y0 + block <= cam.pageHeightMm(); y0 += block)
    for (double x0 = 0.0; x0 + block <= cam.pageWidthMm(); x0 += block) {
      // Only squares wholly on the slope, a millimetre clear of its edges.
      bool inside = true;
      double target = 0.0;
      int n = 0;
      for (int y = 0; y < tone.height && inside; ++y)
        for (int x = 0; x < tone.width; ++x) {
          const glm::dvec2 p = cam.PageFromScreen({x + 0.5, y + 0.5});
          if (p.x < x0 - 1 || p.y < y0 - 1 || p.x > x0 + block + 1 || p.y > y0 + block + 1)
            continue;
          if (tone.at(x, y)[1] == 0) {
            inside = false;
            break;
          }
          target += 1.0 - tone.at(x, y)[0] / 255.0;
          ++n;
        }
      if (!inside || n == 0) continue;
      target /= n;
      double cover = 0.0;
      int m = 0;
      for (int y = static_cast<int>(y0 * pxPerMm); y < static_cast<int>((y0 + block) * pxPerMm);
           ++y)
        for (int x = static_cast<int>(x0 * pxPerMm); x < static_cast<int>((x0 + block) * pxPerMm);
             ++x, ++m)
          cover += ink[static_cast<size_t>(y) * inkW + x];
      const double e = (cover / m - target) / target;
      sum2 += e * e;
      ++blocks;
    }
  ASSERT_GT(blocks, 300);
  EXPECT_LT(std::sqrt(sum2 / blocks), 0.165);
}

TEST(Hachures, LineEndsOnAUniformSlopeDoNotLineUpAcrossIt) {
  // Ends placed independently along the slope measure 1; with one d_test for
  // every line, lines crowding alike ended in rows across the slope (1.85).
  for (double dash : {0.0, 3.0}) {
    SCOPED_TRACE(dash);
    lines::HachureParams h = Pen();
    h.strokeLengthMm = dash;
    h.maxTone = 1.0;  // dense lines, many ends
    lines::StrokeDrawing d = ConvergingSlope(h);
    lines::EndAlignmentParams ep;
    ep.penWidthMm = h.penWidthMm;
    lines::EndAlignment a = lines::MeasureEndAlignment(d.visible, ep);
    ASSERT_GT(a.ends, dash > 0 ? 1000u : 100u);
    EXPECT_LT(a.alignment, 1.2);
  }
}

}  // namespace
}  // namespace penrelief

namespace penrelief {
namespace {

TEST(Hachures, TheCeilingKeepsASteepPlaneInFullShadowAsLinesAPenWidthApart) {
  // A 60 degree slope facing west, lit from the east: W / MW is 0.87, which
  // without the ceiling stood lines 0.8 pen widths apart (solid ink).
  const double slope = std::tan(60.0 * std::numbers::pi / 180.0);
  auto plane = [&](double x, double) { return 2000.0 + slope * x; };
  terrain::BSplineSurface s = test::SurfaceOf(41, 41, 20.0, plane);
  const double altitude = -(90.0 - 60.0);
  glm::dvec3 n = glm::normalize(glm::dvec3(-slope, 0, 1));
  glm::dvec3 centre(400, 400, 2000 + slope * 400);
  terrain::Camera cam(test::PageView(centre + 2000.0 * n, 90, altitude, 20), {0, 0});
  lines::StyleParams style;
  style.lightAzimuthDeg = 90;  // behind the face
  ASSERT_LT(glm::dot(n, mesh::LightVector(style.lightAzimuthDeg, style.lightAltitudeDeg)), 0.0);
  const lines::HachureParams h = Pen();
  ASSERT_GT(lines::HachureTone(n, mesh::LightVector(90, 45), style), 0.8);
  lines::StrokeDrawing d = Hachures(s, cam, style, h);
  ASSERT_GT(d.hachures.lines, 20u);
  for (double row : {30.0, 60.0, 90.0}) {
    std::vector<double> xs = RowCrossings(d.visible, row, h.penWidthMm);
    std::vector<double> gaps;  // paper between neighbouring lines
    for (size_t i = 1; i < xs.size(); ++i) gaps.push_back(xs[i] - xs[i - 1] - h.penWidthMm);
    ASSERT_GT(gaps.size(), 20u);
    EXPECT_GE(Quantile(gaps, 0.05), 0.99 * h.penWidthMm) << "row " << row;
  }
}

TEST(Hachures, CeiledToneMapsTheToneAboveMinToneOntoTheCeiling) {
  lines::HachureParams h = Pen();
  h.minTone = 0.05;
  h.maxTone = 0.5;
  EXPECT_EQ(lines::CeiledTone(0.03, h), 0.03);  // paper stays paper
  EXPECT_DOUBLE_EQ(lines::CeiledTone(0.05, h), 0.05);
  EXPECT_DOUBLE_EQ(lines::CeiledTone(1.0, h), 0.5);
  EXPECT_NEAR(lines::CeiledTone(0.525, h), 0.275, 1e-12);
  h.maxTone = 1.0;
  EXPECT_DOUBLE_EQ(lines::CeiledTone(0.7, h), 0.7);
}

TEST(Hachures, ViewLightComesFromThePicturesUpperLeftForEveryCameraAzimuth) {
  for (double az : {0.0, 90.0, 200.0, 315.0}) {
    for (double alt : {-90.0, -30.0, 0.0}) {
      SCOPED_TRACE(std::to_string(az) + " " + std::to_string(alt));
      terrain::Camera cam(test::PageView({0, 0, 1000}, az, alt, 30), {0, 0});
      lines::StyleParams style;
      style.light = lines::LightMode::View;
      style.lightAltitudeDeg = 45;
      lines::StyleParams lit = lines::LitFor(style, cam);
      EXPECT_EQ(lit.light, lines::LightMode::Fixed);
      glm::dvec3 l = mesh::LightVector(lit.lightAzimuthDeg, lit.lightAltitudeDeg);
      // In the picture: up and to the left at 45 degrees, raised 45 degrees towards the eye.
      const double x = glm::dot(l, cam.right()), y = glm::dot(l, cam.up());
      const double z = -glm::dot(l, cam.forward());
      EXPECT_NEAR(std::atan2(y, x) * 180 / std::numbers::pi, 135.0, 1e-9);
      EXPECT_NEAR(std::asin(z) * 180 / std::numbers::pi, 45.0, 1e-9);
      if (alt == -90.0) {  // a map: the north-west light when north is up
        EXPECT_NEAR(std::fmod(lit.lightAzimuthDeg - az + 720.0, 360.0), 315.0, 1e-9);
        EXPECT_NEAR(lit.lightAltitudeDeg, 45.0, 1e-9);
      }
      if (alt == 0.0) {  // a level panorama: over the viewer's left shoulder, 30 degrees up
        EXPECT_NEAR(std::fmod(lit.lightAzimuthDeg - az + 720.0, 360.0),
                    180.0 + std::atan(0.5 / std::sqrt(0.5)) * 180 / std::numbers::pi, 1e-9);
        EXPECT_NEAR(lit.lightAltitudeDeg, 30.0, 1e-9);
      }
    }
  }
  lines::StyleParams fixed;
  fixed.lightAzimuthDeg = 123;
  EXPECT_EQ(lines::LitFor(fixed, terrain::Camera(test::PageView({0, 0, 1000}, 40, -20, 30), {0, 0}))
                .lightAzimuthDeg,
            123);
}

}  // namespace
}  // namespace penrelief

namespace penrelief {
namespace {

const std::string kBase =
    "[dem]\npath = \"x.tif\"\n[view]\neasting_m = 0\nnorthing_m = 0\nelevation_m = 100\n";

// The one-line error a scene text gets (empty when it parses).
std::string SceneError(const std::string& text) {
  try {
    scene::ParseScene(text, "s.toml");
  } catch (const Error& e) {
    EXPECT_EQ(e.exitCode(), 2) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    return e.what();
  }
  return {};
}

TEST(PenScene, MaxToneLightAndPenAreCheckedWithTheirRanges) {
  EXPECT_EQ(scene::ParseScene(kBase, "s.toml").hachures.maxTone, 0.5);
  EXPECT_EQ(scene::ParseScene(kBase + "[style]\nmax_tone = 1\n", "s.toml").hachures.maxTone, 1.0);
  std::string e = SceneError(kBase + "[style]\nmin_tone = 0.2\nmax_tone = 0.2\n");
  EXPECT_NE(e.find("style.max_tone = 0.2 is out of range: must be in (0.2, 1]"), std::string::npos)
      << e;
  e = SceneError(kBase + "[style]\nmax_tone = 1.5\n");
  EXPECT_NE(e.find("style.max_tone"), std::string::npos) << e;
  EXPECT_NE(e.find("(0.05, 1]"), std::string::npos) << e;
  e = SceneError(kBase + "[style]\nlight = \"sun\"\n");
  EXPECT_NE(e.find("style.light"), std::string::npos) << e;
  EXPECT_NE(e.find("\"view\""), std::string::npos) << e;
  EXPECT_NE(e.find("\"fixed\""), std::string::npos) << e;
  // A 1600 x 1000 px view is a 564 x 353 mm page; a 10 mm pen is wider than a 50th of it.
  e = SceneError(kBase + "[style]\nmethod = \"hachures\"\npen_width_mm = 10\n");
  EXPECT_NE(e.find("style.pen_width_mm = 10 is too wide"), std::string::npos) << e;
  EXPECT_NE(e.find("must be in [0.01, 7.05"), std::string::npos) << e;
  EXPECT_TRUE(SceneError(kBase + "[style]\nmethod = \"hachures\"\npen_width_mm = 7\n").empty());
}

TEST(PenScene, TheLightFollowsTheViewUnlessAnAzimuthIsGiven) {
  using lines::LightMode;
  EXPECT_EQ(scene::ParseScene(kBase, "s.toml").style.light, LightMode::View);
  scene::Scene fixed = scene::ParseScene(kBase + "[style]\nlight_azimuth_deg = 70\n", "s.toml");
  EXPECT_EQ(fixed.style.light, LightMode::Fixed);
  EXPECT_EQ(fixed.style.lightAzimuthDeg, 70);
  // In one file an explicit azimuth wins.
  EXPECT_EQ(
      scene::ParseScene(kBase + "[style]\nlight = \"view\"\nlight_azimuth_deg = 70\n", "s.toml")
          .style.light,
      LightMode::Fixed);
  // Over a base with an azimuth (Figure 13's), a nearer light = "view" replaces it, and back.
  test::ScratchDir dir;
  dir.Write("base.toml", kBase + "[style]\nlight_azimuth_deg = 250\n");
  EXPECT_EQ(
      scene::LoadScene(dir.Write("v.toml", "extends = \"base.toml\"\n[style]\nlight = \"view\"\n"))
          .style.light,
      LightMode::View);
  dir.Write("vb.toml", kBase + "[style]\nlight = \"view\"\n");
  scene::Scene over = scene::LoadScene(
      dir.Write("a.toml", "extends = \"vb.toml\"\n[style]\nlight_azimuth_deg = 100\n"));
  EXPECT_EQ(over.style.light, LightMode::Fixed);
  EXPECT_EQ(over.style.lightAzimuthDeg, 100);
}

TEST(PenScene, FiguresThirteenToSeventeenKeepThePapersMethodAndLight) {
  const std::vector<std::pair<std::string, double>> figs = {
      {"fig13", 250}, {"fig14", 250}, {"fig15", 250}, {"fig16", 250}, {"fig17", 70}};
  for (const auto& [name, azimuth] : figs) {
    scene::Scene s = scene::LoadScene(test::SourcePath("scenes/" + name + ".toml"));
    EXPECT_EQ(s.hachures.method, lines::DrawMethod::Drainage) << name;
    EXPECT_EQ(s.style.light, lines::LightMode::Fixed) << name;
    EXPECT_EQ(s.style.lightAzimuthDeg, azimuth) << name;
    EXPECT_EQ(s.style.lightAltitudeDeg, 45) << name;
  }
  // The demo's scene extends Figure 13's view but lights it from the view.
  scene::Scene demo = scene::LoadScene(test::SourcePath("scenes/plot_a4_hachures.toml"));
  EXPECT_EQ(demo.hachures.method, lines::DrawMethod::Hachures);
  EXPECT_EQ(demo.style.light, lines::LightMode::View);
}

}  // namespace
}  // namespace penrelief
