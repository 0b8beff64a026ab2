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
#include "render/scene/pipeline.h"
#include "render/scene/scene.h"
#include "render/terrain/terrain.h"
#include "tests/test_util.h"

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
    lines::ToneLayout layout = lines::LayoutForTone(tone, style, h);
    lines::StrokeDrawing d = Hachures(s, cam, style, h);
    ASSERT_GT(d.hachures.lines, 20u);
    // Lines run along the fall line, which is page-vertical here; they cross
    // each page row once, d_sep apart.
    for (double row : {30.0, 60.0, 90.0}) {
      std::vector<double> xs;
      for (const lines::StrokeSet::Stroke& st : d.visible.strokes) {
        if (st.cls != lines::StrokeClass::FormLine) continue;
        for (uint32_t i = st.first; i + 1 < st.first + st.count; ++i) {
          glm::dvec2 a = d.visible.page[i], b = d.visible.page[i + 1];
          if ((a.y - row) * (b.y - row) > 0 || a.y == b.y) continue;
          xs.push_back(a.x + (row - a.y) / (b.y - a.y) * (b.x - a.x));
          EXPECT_NEAR(d.visible.widthPt[i] * terrain::kMmPerPt, layout.widthMm, 1e-4);
        }
      }
      std::sort(xs.begin(), xs.end());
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
  auto nearHill = [](double x, double y) {
    return 200.0 *
           std::exp(-((x - 1000) * (x - 1000) + (y - 1250) * (y - 1250)) / (2 * 200.0 * 200.0));
  };
  auto farHill = [](double x, double y) {
    return 600.0 *
           std::exp(-((x - 2600) * (x - 2600) + (y - 1250) * (y - 1250)) / (2 * 300.0 * 300.0));
  };
  auto both = [&](double x, double y) { return nearHill(x, y) + farHill(x, y); };
  terrain::Camera cam(test::PageView({-500, 1250, 150}, 90, 0, 40), {0, 0});
  terrain::BSplineSurface s = test::SurfaceOf(141, 101, 25.0, both);
  terrain::BSplineSurface far = test::SurfaceOf(141, 101, 25.0, farHill);
  lines::StrokeDrawing d = Hachures(s, cam, {}, Pen());
  lines::StrokeDrawing alone = Hachures(far, cam, {}, Pen());

  // A point is hidden when the ray from the eye meets the surface before it.
  // The mask passes points within one of its samples (half a pixel) of an
  // outline, so the test looks from a pixel higher.
  auto hidden = [&](const glm::dvec3& p) {
    glm::dvec3 e = cam.eye() + glm::dvec3(0, 0, glm::distance(cam.eye(), p) / cam.focalPx());
    double dist = glm::distance(e, p);
    for (double t = 5.0; t < dist - 30.0; t += 2.0) {
      glm::dvec3 q = e + (p - e) * (t / dist);
      std::optional<glm::dvec2> uv = lines::FastParamsAtXY(s, {q.x, q.y});
      if (uv && s.Position(uv->x, uv->y).z > q.z + 0.5) return true;
    }
    return false;
  };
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
  double t = lines::HachureTone(n, mesh::LightVector(style.lightAzimuthDeg, style.lightAltitudeDeg),
                                style);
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
        "[style]\npen_width_mm = 0\n", "[view]\nprojection = \"fisheye\"\n"}) {
    try {
      scene::ParseScene(base + bad, "s.toml");
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.exitCode(), 2) << e.what();
    }
  }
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
