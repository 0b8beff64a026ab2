// Strokes on analytic surfaces: a tilted plane, a Gaussian hill from the side,
// a hill behind a hill, a symmetric ridge under mirrored light, flats and pits.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <random>
#include <set>

#include "render/lines/stroke_io.h"
#include "render/scene/pipeline.h"
#include "tests/support/svg_reader.h"
#include "tests/support/terrain_fixtures.h"
#include "tests/support/test_util.h"
#include "toolpath/svg_input.h"

namespace penrelief {
namespace {

terrain::ViewParams Level(double easting, double northing, double elevation, double azimuth,
                          double fov) {
  return test::LookFrom({easting, northing, elevation}, azimuth, 0, fov, {640, 400});
}

lines::StrokeDrawing DrawOf(const terrain::BSplineSurface& s, const terrain::Camera& cam,
                            const lines::StyleParams& style, mesh::TessellationParams tp = {},
                            lines::MaskParams mp = {}) {
  mesh::SurfaceMesh mesh = mesh::Tessellate(s, cam, tp);
  return lines::DrawStrokes(mesh, cam, style, mp);
}

size_t Count(const lines::StrokeSet& set, lines::StrokeClass c) {
  size_t n = 0;
  for (const auto& s : set.strokes) n += s.cls == c;
  return n;
}

// Screen row of the topmost surface point in column x (the horizon of `f` seen
// from a level camera), sampled every metre of depth; NaN where f is below `minZ`.
double AnalyticHorizon(const terrain::Camera& cam, const std::function<double(double, double)>& f,
                       double x, double tMax, double minZ, glm::dvec2 lo, glm::dvec2 hi) {
  double s = (x - cam.width() / 2.0) / cam.focalPx();
  glm::dvec3 dir = cam.forward() + s * cam.right();
  double best = NAN;
  for (double t = 10; t < tMax; t += 1.0) {
    glm::dvec3 g = cam.eye() + t * dir;
    if (g.x < lo.x || g.y < lo.y || g.x > hi.x || g.y > hi.y) continue;
    double z = f(g.x, g.y);
    if (z < minZ) continue;
    double y = cam.height() / 2.0 - cam.focalPx() * (z - cam.eye().z) / t;
    if (std::isnan(best) || y < best) best = y;
  }
  return best;
}

TEST(Strokes, TiltedPlaneHasNoSilhouettesAndStraightDownhillFormLinesOfTheFormulaWidth) {
  auto plane = [](double, double y) { return 500.0 + 0.3 * y; };  // rises to the north
  terrain::BSplineSurface s = test::SurfaceOf(40, 40, 50.0, plane);
  terrain::ViewParams v = Level(975, -600, 2200, 0, 50);
  v.altitudeDeg = -45;
  terrain::Camera cam(v, {0, 0});
  lines::StyleParams style;
  style.minWidthPt = 0.0;  // draw every drainage edge
  glm::dvec3 n = glm::normalize(glm::dvec3(0, -0.3, 1));
  double expected = lines::FormLineWidth(
      n, mesh::LightVector(style.lightAzimuthDeg, style.lightAltitudeDeg), style);
  for (double jitter : {0.0, 0.3}) {
    SCOPED_TRACE(jitter);
    mesh::TessellationParams tp;
    tp.jitter = jitter;
    lines::StrokeDrawing d = DrawOf(s, cam, style, tp);
    EXPECT_EQ(Count(d.candidates, lines::StrokeClass::Silhouette), 0u);
    ASSERT_GT(Count(d.candidates, lines::StrokeClass::FormLine), 100u);
    double total = 0, straight = 0;
    glm::dvec2 sum(0.0);
    for (const auto& st : d.candidates.strokes)
      for (uint32_t i = st.first; i + 1 < st.first + st.count; ++i) {
        glm::dvec3 a = d.candidates.world[i], b = d.candidates.world[i + 1];
        EXPECT_LT(b.z, a.z);  // downhill, every step
        glm::dvec2 dir = glm::dvec2(b - a);
        double len = glm::length(dir);
        double off = std::acos(std::clamp(glm::dot(dir / len, glm::dvec2(0, -1)), -1.0, 1.0)) *
                     180 / std::numbers::pi;
        EXPECT_LE(off, 90.0);
        total += len;
        straight += off < 1e-6 ? len : 0;
        sum += dir;
        EXPECT_NEAR(d.candidates.widthPt[i], expected, 1e-5);
      }
    double meanOff =
        std::acos(glm::dot(glm::normalize(sum), glm::dvec2(0, -1))) * 180 / std::numbers::pi;
    EXPECT_LT(meanOff, 3.0);
    // Without jitter the grid has an edge straight down the slope at almost every vertex.
    if (jitter == 0.0) {
      EXPECT_GT(straight / total, 0.9);
    }
  }
}

TEST(Strokes, GaussianHillSilhouetteFollowsTheAnalyticHorizonWithinOnePixel) {
  auto hill = [](double x, double y) {
    return 400.0 *
           std::exp(-((x - 1250) * (x - 1250) + (y - 1250) * (y - 1250)) / (2 * 300.0 * 300.0));
  };
  terrain::BSplineSurface s = test::SurfaceOf(101, 101, 25.0, hill);
  terrain::Camera cam(Level(-1500, 1250, 150, 90, 30), {0, 0});
  lines::StrokeDrawing d = DrawOf(s, cam, {});
  // The topmost visible silhouette point in each pixel column.
  std::map<int, double> top;
  for (const auto& st : d.visible.strokes) {
    if (st.cls != lines::StrokeClass::Silhouette) continue;
    for (uint32_t i = st.first; i < st.first + st.count; ++i) {
      glm::dvec2 px = d.visible.page[i] / cam.mmPerPx();
      int col = static_cast<int>(std::floor(px.x));
      if (!top.count(col) || px.y < top[col]) top[col] = px.y;
    }
  }
  int compared = 0;
  for (int col = 0; col < cam.width(); ++col) {
    double h = AnalyticHorizon(cam, hill, col + 0.5, 6000, 20.0, {0, 0}, {2500, 2500});
    if (std::isnan(h) || !top.count(col)) continue;
    EXPECT_NEAR(top[col], h, 1.0) << "column " << col;
    ++compared;
  }
  EXPECT_GT(compared, 200);
}

TEST(Strokes, HillBehindAHillIsHiddenBelowTheNearSilhouetteAndSeenAboveIt) {
  auto nearHill = [](double x, double y) { return test::Gauss(x, y, 1000, 1250, 200, 200); };
  auto farHill = [](double x, double y) { return test::Gauss(x, y, 2600, 1250, 600, 300); };
  auto both = [&](double x, double y) { return nearHill(x, y) + farHill(x, y); };
  terrain::BSplineSurface s = test::SurfaceOf(141, 101, 25.0, both);
  terrain::Camera cam(Level(-500, 1250, 120, 90, 40), {0, 0});
  // The mask alone hides the far hill: the tessellation keeps the facets the
  // occluder would drop, so hidden strokes exist to be hidden.
  mesh::TessellationParams keepHidden;
  keepHidden.occlusionCulling = false;
  lines::StrokeDrawing d = DrawOf(s, cam, {}, keepHidden);
  std::string svg = lines::EncodeSvg(d.visible, {});
  test::SvgDrawing parsed = test::ParseSvg(svg);
  ASSERT_FALSE(parsed.lines.empty());

  // World position of each visible point, keyed by its page position in micrometres.
  std::map<std::pair<long, long>, glm::dvec3> worldAt;
  auto key = [](glm::dvec2 mm) {
    return std::pair{std::lround(mm.x * 1000), std::lround(mm.y * 1000)};
  };
  for (size_t i = 0; i < d.visible.world.size(); ++i)
    worldAt[key(d.visible.page[i])] = d.visible.world[i];

  std::vector<double> nearTop(cam.width());
  for (int c = 0; c < cam.width(); ++c)
    nearTop[c] = AnalyticHorizon(cam, nearHill, c + 0.5, 1800, 1.0, {0, 0}, {1800, 2500});
  int farAbove = 0, checked = 0;
  for (const test::SvgPolyline& line : parsed.lines)
    for (glm::dvec2 mm : line.points) {
      auto it = worldAt.find(key(mm));
      ASSERT_NE(it, worldAt.end()) << "SVG point not among the visible pieces";
      if (it->second.x < 1900) continue;  // near hill
      glm::dvec2 px = mm / cam.mmPerPx();
      int col = std::clamp(static_cast<int>(px.x), 0, cam.width() - 1);
      if (std::isnan(nearTop[col])) continue;
      ++checked;
      EXPECT_LE(px.y, nearTop[col] + 1.0)
          << "far-hill stroke below the near silhouette at column " << col;
      farAbove += px.y < nearTop[col] - 3.0;
    }
  EXPECT_GT(checked, 100);
  EXPECT_GT(farAbove, 100);
  // Not vacuous: the far hill has strokes on its surface behind the near hill.
  int farBehind = 0;
  for (size_t i = 0; i < d.candidates.world.size(); ++i) {
    if (d.candidates.world[i].x < 2200) continue;
    terrain::ScreenPoint sp = cam.Project(d.candidates.world[i]);
    int col = std::clamp(static_cast<int>(sp.px.x), 0, cam.width() - 1);
    if (!std::isnan(nearTop[col]) && sp.px.y > nearTop[col] + 3.0) ++farBehind;
  }
  EXPECT_GT(farBehind, 100);
}

TEST(Strokes, MirroredLightOverASymmetricRidgeMirrorsTheInk) {
  auto ridge = [](double x, double) {
    return 300.0 * std::exp(-(x - 1000) * (x - 1000) / (2 * 250.0 * 250.0));
  };
  terrain::BSplineSurface s = test::SurfaceOf(81, 41, 25.0, ridge);
  terrain::ViewParams v = Level(1000, 500, 2500, 0, 60);
  v.widthPx = 400;
  v.heightPx = 250;
  v.altitudeDeg = -90;
  terrain::Camera cam(v, {0, 0});
  auto ink = [&](double lightAz, bool east) {
    lines::StyleParams style;
    style.lightAzimuthDeg = lightAz;
    style.minWidthPt = 0.0;  // the lit slope would otherwise draw nothing to compare
    lines::StrokeDrawing d = DrawOf(s, cam, style);
    double sum = 0;
    for (const auto& st : d.visible.strokes) {
      if (st.cls != lines::StrokeClass::FormLine) continue;
      for (uint32_t i = st.first; i + 1 < st.first + st.count; ++i) {
        glm::dvec3 a = d.visible.world[i], b = d.visible.world[i + 1];
        if (((a.x + b.x) / 2 > 1000) != east) continue;
        sum += glm::length(glm::dvec2(b - a)) * d.visible.widthPt[i];
      }
    }
    return sum;
  };
  double eastLitFromEast = ink(90, true), westLitFromWest = ink(270, false);
  double westLitFromEast = ink(90, false), eastLitFromWest = ink(270, true);
  EXPECT_GT(eastLitFromEast, 0.0);
  EXPECT_NEAR(eastLitFromEast / westLitFromWest, 1.0, 0.02);
  EXPECT_NEAR(westLitFromEast / eastLitFromWest, 1.0, 0.02);
  EXPECT_GT(westLitFromEast, 1.5 * eastLitFromEast);  // the shaded slope carries the weight
}

TEST(Strokes, FlatsDrawNothingAndPitsNeverLoop) {
  terrain::ViewParams v = test::LookFrom({500, 500, 1500}, 0, -90, 60, {640, 400});
  terrain::Camera cam(v, {0, 0});
  lines::StyleParams style;
  style.minWidthPt = 0.0;
  terrain::BSplineSurface flat =
      test::SurfaceOf(41, 41, 25.0, [](double, double) { return 300.0; });
  lines::StrokeDrawing d = DrawOf(flat, cam, style);
  EXPECT_EQ(d.formLines.drainageEdges, 0u);
  EXPECT_TRUE(d.candidates.strokes.empty());

  auto bowl = [](double x, double y) {
    return 100.0 + 2e-4 * ((x - 500) * (x - 500) + (y - 500) * (y - 500));
  };
  terrain::BSplineSurface pit = test::SurfaceOf(41, 41, 25.0, bowl);
  mesh::SurfaceMesh mesh = mesh::Tessellate(pit, cam, {});
  BigVector<uint32_t> sinks =
      lines::DrainageSinks(mesh, mesh::BuildVertexAdjacency(mesh), style.minSlope);
  size_t lowest = 0;
  for (size_t i = 0; i < mesh.VertexCount(); ++i)
    if (mesh.positions[i].z < mesh.positions[lowest].z) lowest = i;
  EXPECT_EQ(sinks[lowest], lines::kNoSink);
  for (size_t i = 0; i < mesh.VertexCount(); ++i) {
    if (sinks[i] == lines::kNoSink) continue;
    EXPECT_LT(mesh.positions[sinks[i]].z, mesh.positions[i].z);
  }
  lines::StrokeDrawing a = lines::DrawStrokes(mesh, cam, style, {}),
                       b = lines::DrawStrokes(mesh, cam, style, {});
  ASSERT_GT(a.formLines.drawnEdges, 100u);
  for (const auto& st : a.candidates.strokes)
    for (uint32_t i = st.first; i + 1 < st.first + st.count; ++i)
      EXPECT_LT(a.candidates.world[i + 1].z, a.candidates.world[i].z);
  EXPECT_EQ(lines::EncodeSvg(a.visible, {}),
            lines::EncodeSvg(b.visible, {}));  // ties break the same way
}

TEST(Strokes, FormLinesCarryEveryDrawnDrainageEdgeExactlyOnce) {
  terrain::BSplineSurface s = test::SurfaceOf(41, 41, 25.0, [](double x, double y) {
    return 200 + 90 * std::sin(x / 140) * std::cos(y / 160) + 0.1 * x;
  });
  terrain::ViewParams v = Level(500, -200, 900, 0, 60);
  v.altitudeDeg = -40;
  terrain::Camera cam(v, {0, 0});
  for (double minWidth : {0.0, 1.0}) {
    lines::StyleParams style;
    style.minWidthPt = minWidth;
    lines::StrokeDrawing d = DrawOf(s, cam, style);
    std::set<std::pair<uint64_t, uint64_t>> segments;
    size_t count = 0;
    auto key = [](const glm::dvec3& p) {
      return (static_cast<uint64_t>(std::llround(p.x * 1e3)) << 32) ^
             static_cast<uint64_t>(std::llround(p.y * 1e3));
    };
    for (const auto& st : d.candidates.strokes) {
      if (st.cls != lines::StrokeClass::FormLine) continue;
      ASSERT_GE(st.count, 2u);
      for (uint32_t i = st.first; i + 1 < st.first + st.count; ++i, ++count)
        segments.insert({key(d.candidates.world[i]), key(d.candidates.world[i + 1])});
    }
    EXPECT_EQ(count, d.formLines.drawnEdges) << "min width " << minWidth;
    EXPECT_EQ(segments.size(), count) << "a drainage edge drawn twice";
    if (minWidth == 0.0) {
      EXPECT_EQ(d.formLines.drawnEdges, d.formLines.drainageEdges);
    }
  }
}

TEST(Strokes, StrokesCrossingTheNearPlaneAreCutInFrontOfIt) {
  // Two metres above a slope, looking along it: the nearest facets straddle
  // the near plane, and so do strokes on them.
  terrain::BSplineSurface s =
      test::SurfaceOf(41, 41, 25.0, [](double, double y) { return 100 + 0.2 * y; });
  terrain::ViewParams v = Level(500, 300, 100 + 0.2 * 300 + 2, 0, 90);
  v.altitudeDeg = -30;
  v.nearM = 5;
  terrain::Camera cam(v, {0, 0});
  lines::StyleParams style;
  style.minWidthPt = 0.0;
  lines::StrokeDrawing d = DrawOf(s, cam, style);
  size_t crossing = 0;
  for (const auto& st : d.candidates.strokes)
    for (uint32_t i = st.first; i + 1 < st.first + st.count; ++i)
      crossing += (cam.Depth(d.candidates.world[i]) < cam.nearM()) !=
                  (cam.Depth(d.candidates.world[i + 1]) < cam.nearM());
  EXPECT_GT(crossing, 0u);
  ASSERT_FALSE(d.visible.strokes.empty());
  for (size_t i = 0; i < d.visible.world.size(); ++i) {
    EXPECT_GE(cam.Depth(d.visible.world[i]), cam.nearM() * (1 - 1e-9));
    EXPECT_TRUE(std::isfinite(d.visible.page[i].x) && std::isfinite(d.visible.page[i].y));
  }
}

TEST(Strokes, LinesOnAVisibleSurfaceAreNotHiddenByIt) {
  // Seen from straight above, every point of a height field is visible: convex or concave.
  terrain::ViewParams v = test::LookFrom({500, 500, 1500}, 0, -90, 60, {640, 400});
  terrain::Camera cam(v, {0, 0});
  lines::StyleParams style;
  style.minWidthPt = 0.0;
  for (double sign : {1.0, -1.0}) {
    auto f = [sign](double x, double y) {
      return 300.0 +
             sign * 250.0 *
                 std::exp(-((x - 500) * (x - 500) + (y - 500) * (y - 500)) / (2 * 180.0 * 180.0));
    };
    terrain::BSplineSurface s = test::SurfaceOf(41, 41, 25.0, f);
    mesh::SurfaceMesh mesh = mesh::Tessellate(s, cam, {});
    lines::StrokeDrawing d = lines::DrawStrokes(mesh, cam, style, {});
    lines::VisibilityMask mask(mesh::RasterizeDepth(mesh, cam, 2), cam,
                               lines::MaskParams{}.depthTolerance);
    // Sample every candidate segment that lies inside the image (1 px in from the border).
    auto inside = [&](glm::dvec2 px) {
      return px.x > 1 && px.y > 1 && px.x < cam.width() - 1 && px.y < cam.height() - 1;
    };
    double candidatePx = 0, visiblePx = 0;
    for (const auto& st : d.candidates.strokes)
      for (uint32_t i = st.first; i + 1 < st.first + st.count; ++i) {
        glm::dvec3 a = d.candidates.world[i], b = d.candidates.world[i + 1];
        glm::dvec2 pa = cam.Project(a).px, pb = cam.Project(b).px;
        if (!inside(pa) || !inside(pb)) continue;
        double len = glm::length(pb - pa);
        for (int k = 0; k < 8; ++k) {
          candidatePx += len / 8;
          visiblePx += mask.Visible(a + (b - a) * ((k + 0.5) / 8)) ? len / 8 : 0;
        }
      }
    EXPECT_GT(candidatePx, 1000.0);
    EXPECT_EQ(visiblePx, candidatePx) << (sign > 0 ? "hill" : "bowl");
  }
}

TEST(Strokes, TheMaskIsTheThreeByThreeFarthestOfTheRasterInEveryBand) {
  // The mask's minimum filter runs in bands of rows on several threads: every
  // sample, band edges included, is the minimum over its 3 x 3 neighbourhood.
  // Seeded random 1/depth on 1600 x 1400 samples (two bands or more).
  std::mt19937 rng(20261225);
  std::uniform_real_distribution<float> U(0.001f, 0.01f);
  mesh::DepthRaster r;
  r.width = 1600;
  r.height = 1400;
  r.invDepth.resize(static_cast<size_t>(r.width) * r.height);
  for (float& v : r.invDepth) v = U(rng);
  const mesh::DepthRaster copy = r;
  terrain::Camera cam(test::LookFrom({0, 0, 1000}, 0, -30, 60, {r.width, r.height}), {0, 0});
  const lines::VisibilityMask mask(std::move(r), cam, 0.0);
  size_t wrong = 0;
  for (int y = 0; y < copy.height; ++y)
    for (int x = 0; x < copy.width; ++x) {
      float far = copy.invDepth[copy.Index(x, y)];
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (x + dx >= 0 && y + dy >= 0 && x + dx < copy.width && y + dy < copy.height)
            far = std::min(far, copy.invDepth[copy.Index(x + dx, y + dy)]);
      const glm::dvec2 px(x + 0.5, y + 0.5);
      wrong += !mask.VisibleAt(px, far) || mask.VisibleAt(px, std::nextafter(far, 0.0f));
    }
  EXPECT_EQ(wrong, 0u);
}

TEST(Strokes, SvgNumbersAreShortAndRounded) {
  lines::StrokeSet set;
  set.pageWidthMm = 100;
  set.pageHeightMm = 50.25;
  set.Add(lines::StrokeClass::FormLine, {glm::dvec3(0.0), glm::dvec3(0.0), glm::dvec3(0.0)},
          {1.0f, 1.0f, 1.0f}, {{12.34, 100.0}, {-0.0004, 0.0005}, {-1.05, 7.1236}});
  std::string svg = lines::EncodeSvg(set, {});
  EXPECT_NE(svg.find("viewBox=\"0 0 100 50.25\""), std::string::npos) << svg;
  // A move, then steps between the rounded points: (12.34, 100), (0, 0.001), (-1.05, 7.124).
  EXPECT_NE(svg.find("d=\"M12.34 100l-12.34-99.999-1.05 7.123\""), std::string::npos) << svg;
  EXPECT_NE(svg.find("stroke-width=\"0.3528\""), std::string::npos) << svg;
  // Separators only where SVG's grammar needs them: ".25" after ".5" needs
  // none, ".5" after "0" does.
  lines::StrokeSet steps;
  steps.pageWidthMm = steps.pageHeightMm = 10;
  steps.Add(lines::StrokeClass::FormLine, std::vector<glm::dvec3>(4, glm::dvec3(0.0)),
            std::vector<float>(4, 1.0f), {{1, 1}, {1.5, 1.25}, {3.5, 2.25}, {3.5, 2.75}});
  const std::string stepped = lines::EncodeSvg(steps, {});
  EXPECT_NE(stepped.find("d=\"M1 1l.5.25 2 1 0 .5\""), std::string::npos) << stepped;
}

// A read-back coordinate as thousandths, as the reference below writes them.
std::string Fixed(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  std::string s = buf;
  while (s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

TEST(Strokes, SvgNumbersRoundHalfAwayFromZeroOnSeededValues) {
  // Each point reads back as llround(v * 1000) thousandths: the steps between
  // points are taken between rounded points, so none accumulates. Seeded
  // values with up to 6 decimals, exact ties among them.
  std::mt19937 rng(1225);
  std::uniform_int_distribution<int64_t> micro(-2'000'000'000, 2'000'000'000);
  std::uniform_int_distribution<int> kind(0, 3);
  auto expect = [](double v) {
    const long long q = std::llround(v * 1000.0);
    const long long a = q < 0 ? -q : q;
    std::string s = std::to_string(a / 1000);
    std::string frac = std::to_string(1000 + a % 1000).substr(1);
    while (!frac.empty() && frac.back() == '0') frac.pop_back();
    if (!frac.empty()) s += "." + frac;
    return (q < 0 ? "-" : "") + s;
  };
  lines::StrokeSet set;
  set.pageWidthMm = set.pageHeightMm = 100;
  std::vector<glm::dvec2> page;
  for (int i = 0; i < 2000; ++i) {
    const int64_t m = micro(rng);
    const double v = kind(rng) == 0 ? (m / 1000) / 1000.0 + (m < 0 ? -0.0005 : 0.0005)
                                    : static_cast<double>(m) / 1e6;
    page.push_back({v, -v});
  }
  set.Add(lines::StrokeClass::FormLine, std::vector<glm::dvec3>(page.size(), glm::dvec3(0.0)),
          std::vector<float>(page.size(), 1.0f), page);
  const test::SvgDrawing svg = test::ParseSvg(lines::EncodeSvg(set, {}));
  ASSERT_EQ(svg.lines.size(), 1u);
  ASSERT_EQ(svg.lines[0].points.size(), page.size());
  for (size_t i = 0; i < page.size(); ++i) {
    const glm::dvec2 got = svg.lines[0].points[i];
    ASSERT_EQ(Fixed(got.x), expect(page[i].x)) << i << " " << page[i].x;
    ASSERT_EQ(Fixed(got.y), expect(page[i].y)) << i << " " << page[i].y;
  }
}

// What the renderer writes now (paths: a move, then steps between rounded
// points) reads back as its strokes' points to the micrometre, its widths
// quantized, on a seeded drawing of many strokes in two layers.
TEST(Strokes, SvgReadsBackThroughTheToolpathsReaderToTheMicrometre) {
  std::mt19937 rng(251226);
  std::uniform_real_distribution<double> U(0, 1);
  lines::StrokeSet set;
  set.pageWidthMm = 420;
  set.pageHeightMm = 297;
  for (int k = 0; k < 3000; ++k) {
    const auto cls = k % 7 == 0 ? lines::StrokeClass::Silhouette : lines::StrokeClass::FormLine;
    std::vector<glm::dvec2> page{{420 * U(rng), 297 * U(rng)}};
    for (int i = 1; i < 30; ++i)
      page.push_back(page.back() +
                     glm::dvec2(U(rng) - 0.5, U(rng) - 0.5) * (i % 9 == 0 ? 50.0 : 2.0));
    set.Add(cls, std::vector<glm::dvec3>(page.size(), glm::dvec3(0.0)),
            std::vector<float>(page.size(), 1.0f), page);
  }
  const toolpath::Drawing d = toolpath::ParseSvgDrawing(lines::EncodeSvg(set, {}), "paths.svg");
  EXPECT_EQ(d.layers, (std::vector<std::string>{"form-lines", "silhouettes"}));
  ASSERT_EQ(d.pts.size(), set.page.size());
  // Form lines come first in the file, then silhouettes, each in stroke order.
  size_t at = 0;
  for (const auto cls : {lines::StrokeClass::FormLine, lines::StrokeClass::Silhouette})
    for (const lines::StrokeSet::Stroke& st : set.strokes) {
      if (st.cls != cls) continue;
      for (uint32_t i = st.first; i < st.first + st.count; ++i, ++at) {
        const glm::dvec2 want = glm::round(set.page[i] * 1000.0) / 1000.0;
        ASSERT_LT(std::abs(d.pts[at].x - want.x), 1e-9) << at;
        ASSERT_LT(std::abs(d.pts[at].y - want.y), 1e-9) << at;
        ASSERT_EQ(d.widthMm[at], 0.3528f) << at;
      }
    }
}

TEST(Strokes, SvgOfAManyPointDrawingHoldsEveryStrokeOnceInOrder) {
  // Large drawings are encoded in runs of strokes on several threads: every
  // class's polylines still come in stroke order, one per width run, each
  // once. Seeded strokes of both classes, interleaved, 320k points.
  std::mt19937 rng(20261225);
  std::uniform_real_distribution<double> U(0, 1);
  lines::StrokeSet set;
  set.pageWidthMm = 400;
  set.pageHeightMm = 300;
  for (int k = 0; k < 8000; ++k) {
    const auto cls = U(rng) < 0.2 ? lines::StrokeClass::Silhouette : lines::StrokeClass::FormLine;
    std::vector<glm::dvec3> world(40, glm::dvec3(0.0));
    std::vector<float> widths;
    std::vector<glm::dvec2> page;
    for (int i = 0; i < 40; ++i) {
      widths.push_back(i < 20 ? 1.0f : 2.0f);
      page.push_back({std::round(400000 * U(rng)) / 1000, std::round(300000 * U(rng)) / 1000});
    }
    set.Add(cls, world, widths, page);
  }
  ASSERT_GT(set.page.size(), size_t{1} << 18);
  const test::SvgDrawing svg = test::ParseSvg(lines::EncodeSvg(set, {}));
  for (const auto& [cls, layer] : {std::pair{lines::StrokeClass::FormLine, "form-lines"},
                                   std::pair{lines::StrokeClass::Silhouette, "silhouettes"}}) {
    // Each stroke is two width runs: points 0-20 and 20-39.
    std::vector<glm::dvec2> expected;
    for (const lines::StrokeSet::Stroke& st : set.strokes)
      if (st.cls == cls)
        for (uint32_t i : {0u, 20u, 20u, 39u}) expected.push_back(set.page[st.first + i]);
    std::vector<glm::dvec2> got;
    for (const test::SvgPolyline& line : svg.lines)
      if (line.layer == layer) {
        got.push_back(line.points.front());
        got.push_back(line.points.back());
      }
    ASSERT_EQ(got.size(), expected.size()) << layer;
    for (size_t i = 0; i < got.size(); ++i)
      ASSERT_LT(glm::length(got[i] - expected[i]), 1e-9) << layer << " end " << i;
  }
}

TEST(Strokes, SvgIsDeterministicWithLayersViewBoxAndRoundCaps) {
  terrain::BSplineSurface s = test::SurfaceOf(41, 41, 25.0, [](double x, double y) {
    return 100 + 80 * std::sin(x / 150) * std::cos(y / 170);
  });
  terrain::ViewParams v = Level(500, -300, 600, 0, 60);
  v.altitudeDeg = -30;
  v.pageWidthMm = 420;
  v.pageHeightMm = 297;
  terrain::Camera cam(v, {0, 0});
  lines::StrokeDrawing d = DrawOf(s, cam, {});
  std::string a = lines::EncodeSvg(d.visible, {}),
              b = lines::EncodeSvg(DrawOf(s, cam, {}).visible, {});
  EXPECT_EQ(a, b);
  test::SvgDrawing svg = test::ParseSvg(a);
  EXPECT_EQ(svg.width, "420mm");
  EXPECT_EQ(svg.height, "297mm");
  ASSERT_EQ(svg.viewBox.size(), 4u);
  EXPECT_DOUBLE_EQ(svg.viewBox[2], 420.0);
  EXPECT_TRUE(svg.layersAreInkscapeLayers);
  EXPECT_EQ(svg.layers, (std::vector<std::string>{"form-lines", "silhouettes"}));
  EXPECT_NE(a.find("stroke-linecap=\"round\""), std::string::npos);
  // Lengths survive the round trip through the SVG text (3 decimals of a millimetre).
  std::array<double, lines::kStrokeClassCount> len = lines::PageLengthMm(d.visible);
  EXPECT_NEAR(test::LayerLengthMm(svg, "form-lines"), len[1], 1e-3 * len[1] + 0.1);
  EXPECT_NEAR(test::LayerLengthMm(svg, "silhouettes"), len[0], 1e-3 * len[0] + 0.1);
  // Every polyline's width is a whole number of 0.25 pt steps, at least one.
  for (const auto& line : svg.lines) {
    double steps = line.widthMm / (0.25 * terrain::kMmPerPt);
    EXPECT_GE(steps, 0.999);
    EXPECT_NEAR(steps, std::round(steps), 2e-3) << line.widthMm;
  }
  // The PNG preview puts ink where strokes are and nowhere on an empty set.
  Image ink = lines::RasterizeInk(d.visible, 420, 297, 1.0);
  size_t dark = 0;
  for (uint8_t p : ink.pixels) dark += p < 128;
  EXPECT_GT(dark, 100u);
  lines::StrokeSet none;
  none.pageWidthMm = 10;
  Image blank = lines::RasterizeInk(none, 10, 10, 1.0);
  for (uint8_t p : blank.pixels) EXPECT_EQ(p, 255);
}

}  // namespace
}  // namespace penrelief
