// SVG input of the toolpath stage: path commands, shapes, flattening,
// transforms, units, widths, layers, the renderer's own SVG and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <numbers>
#include <sstream>

#include "core/error.h"
#include "tests/support/errors.h"
#include "toolpath/svg_input.h"

namespace penrelief {
namespace {

constexpr const char* kMmPage = R"(width="100mm" height="100mm" viewBox="0 0 100 100")";

// An SVG whose user unit is 1 mm unless `svgAttrs` says otherwise.
toolpath::Drawing Parse(const std::string& body, const std::string& svgAttrs = kMmPage,
                        const toolpath::SvgReadOptions& options = {}) {
  std::string text =
      "<svg xmlns=\"http://www.w3.org/2000/svg\" " + svgAttrs + ">\n" + body + "\n</svg>\n";
  return toolpath::ParseSvgDrawing(text, "t.svg", options);
}

std::vector<glm::dvec2> Points(const toolpath::Drawing& d, size_t line) {
  const toolpath::Drawing::Line& l = d.lines.at(line);
  return {d.pts.begin() + l.first, d.pts.begin() + l.first + l.count};
}

void ExpectPoints(const std::vector<glm::dvec2>& got, const std::vector<glm::dvec2>& want,
                  double eps = 1e-9) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_NEAR(got[i].x, want[i].x, eps) << "point " << i;
    EXPECT_NEAR(got[i].y, want[i].y, eps) << "point " << i;
  }
}

double SegmentDistance(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
  glm::dvec2 ab = b - a;
  double len2 = glm::dot(ab, ab);
  double t = len2 > 0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  return glm::length(p - (a + t * ab));
}

double PolylineDistance(glm::dvec2 p, const std::vector<glm::dvec2>& line) {
  double best = 1e300;
  for (size_t i = 0; i + 1 < line.size(); ++i)
    best = std::min(best, SegmentDistance(p, line[i], line[i + 1]));
  return best;
}

// The largest distance from the curve, sampled densely, to the polyline.
double MaxDeviation(const std::function<glm::dvec2(double)>& curve,
                    const std::vector<glm::dvec2>& line) {
  double worst = 0;
  for (int k = 0; k <= 4000; ++k)
    worst = std::max(worst, PolylineDistance(curve(k / 4000.0), line));
  return worst;
}

std::string ErrorOf(const std::function<void()>& f) {
  return test::ErrorOf(f, ErrorKind::Data);
}

TEST(SvgPath, LinesAndClose) {
  toolpath::Drawing d = Parse(R"(<path d="M10 20 L30 40 H50 V60 Z"/>)");
  ASSERT_EQ(d.lines.size(), 1u);
  ExpectPoints(Points(d, 0), {{10, 20}, {30, 40}, {50, 40}, {50, 60}, {10, 20}});
  EXPECT_EQ(d.SegmentCount(), 4u);
  EXPECT_DOUBLE_EQ(d.pageWidthMm, 100);
  EXPECT_DOUBLE_EQ(d.pageHeightMm, 100);
}

TEST(SvgPath, RelativeLinesAndSubpaths) {
  // After z the current point is the subpath's start; m starts a new line.
  toolpath::Drawing d = Parse(R"(<path d="m10 20 l5 5 h10 v-5 z l1 1 m10 0 l1 0"/>)");
  ASSERT_EQ(d.lines.size(), 3u);
  ExpectPoints(Points(d, 0), {{10, 20}, {15, 25}, {25, 25}, {25, 20}, {10, 20}});
  ExpectPoints(Points(d, 1), {{10, 20}, {11, 21}});
  ExpectPoints(Points(d, 2), {{21, 21}, {22, 21}});
}

TEST(SvgPath, ImplicitRepeatsAndNumberSyntax) {
  toolpath::Drawing d = Parse(R"(<path d="M1 2 3 4 5 6"/><path d="m1 2 3 4 1 1"/>
    <path d="M.5.5-1-2L1e-3,2E+1 h+1"/><path d="M0,0 L 1,1 2,2"/>)");
  ASSERT_EQ(d.lines.size(), 4u);
  ExpectPoints(Points(d, 0), {{1, 2}, {3, 4}, {5, 6}});
  ExpectPoints(Points(d, 1), {{1, 2}, {4, 6}, {5, 7}});
  ExpectPoints(Points(d, 2), {{0.5, 0.5}, {-1, -2}, {0.001, 20}, {1.001, 20}});
  ExpectPoints(Points(d, 3), {{0, 0}, {1, 1}, {2, 2}});
}

TEST(SvgPath, CurveEndpointsAndSmoothReflections) {
  // A cubic whose control points are collinear with its ends is a straight line;
  // S reflects the previous second control point, T the previous quadratic one.
  toolpath::Drawing d = Parse(
      R"(<path d="M0 0 C10 0 20 0 30 0"/><path d="M0 10 C0 20 10 20 10 10 S20 0 20 10"/>
         <path d="M0 30 Q5 40 10 30 T20 30"/><path d="M0 50 S10 60 20 50"/>)");
  ASSERT_EQ(d.lines.size(), 4u);
  for (glm::dvec2 p : Points(d, 0)) EXPECT_NEAR(p.y, 0, 1e-12);
  EXPECT_EQ(Points(d, 0).front(), glm::dvec2(0, 0));
  EXPECT_EQ(Points(d, 0).back(), glm::dvec2(30, 0));
  // S: first control point (10,0) = 2 (10,10) - (10,20): the second half
  // mirrors the first through (10,10).
  std::vector<glm::dvec2> s = Points(d, 1);
  EXPECT_EQ(s.back(), glm::dvec2(20, 10));
  auto first = [](double t) {
    double u = 1 - t;
    return 3 * u * u * t * glm::dvec2(0, 20) + 3 * u * t * t * glm::dvec2(10, 20) +
           u * u * u * glm::dvec2(0, 10) + t * t * t * glm::dvec2(10, 10);
  };
  EXPECT_LE(MaxDeviation([&](double t) { return glm::dvec2(20, 20) - first(t); }, s), 0.01);
  // T: the reflected control point is (15,20): the second arch dips below y=30.
  std::vector<glm::dvec2> q = Points(d, 2);
  EXPECT_EQ(q.back(), glm::dvec2(20, 30));
  double lowest = 1e9;
  for (glm::dvec2 p : q)
    if (p.x > 10) lowest = std::min(lowest, p.y);
  EXPECT_NEAR(lowest, 25, 0.011);
  // S without a preceding cubic uses the current point as first control point.
  auto sNoPrev = [](double t) {
    double u = 1 - t;
    return (u * u * u + 3 * u * u * t) * glm::dvec2(0, 50) + 3 * u * t * t * glm::dvec2(10, 60) +
           t * t * t * glm::dvec2(20, 50);
  };
  EXPECT_LE(MaxDeviation(sNoPrev, Points(d, 3)), 0.01);
}

TEST(SvgPath, RelativeAndAbsoluteGiveTheSameDrawing) {
  toolpath::Drawing abs = Parse(
      R"(<path d="M10 10 L20 10 H30 V20 C30 30 40 30 40 20 S50 10 50 20 Q55 30 60 20 T70 20 A5 5 0 0 1 80 20 Z M5 5 L6 6"/>)");
  toolpath::Drawing rel = Parse(
      R"(<path d="m10 10 l10 0 h10 v10 c0 10 10 10 10 0 s10 -10 10 0 q5 10 10 0 t10 0 a5 5 0 0 1 10 0 z m-5 -5 l1 1"/>)");
  ASSERT_EQ(abs.lines.size(), 2u);
  ASSERT_EQ(rel.lines.size(), 2u);
  ExpectPoints(Points(rel, 0), Points(abs, 0), 1e-12);
  ExpectPoints(Points(rel, 1), Points(abs, 1), 1e-12);
}

TEST(SvgFlatten, CubicWithinToleranceWithFewPoints) {
  const glm::dvec2 p0(0, 0), p1(10, 40), p2(60, -20), p3(80, 30);
  auto curve = [&](double t) {
    double u = 1 - t;
    return u * u * u * p0 + 3 * u * u * t * p1 + 3 * u * t * t * p2 + t * t * t * p3;
  };
  size_t previous = 0;
  for (double tol : {1.0, 0.1, 0.01, 0.001}) {
    toolpath::SvgReadOptions o;
    o.flattenToleranceMm = tol;
    toolpath::Drawing d = Parse(R"(<path d="M0 0 C10 40 60 -20 80 30"/>)", kMmPage, o);
    std::vector<glm::dvec2> line = Points(d, 0);
    EXPECT_LE(MaxDeviation(curve, line), tol) << tol;
    // Few points: the uniform-step bound sqrt(3/4 max|second difference| / tol).
    double wang = std::sqrt(
        0.75 * std::max(glm::length(p0 - 2.0 * p1 + p2), glm::length(p1 - 2.0 * p2 + p3)) / tol);
    EXPECT_LE(line.size(), static_cast<size_t>(wang) + 2) << tol;
    EXPECT_GT(line.size(), previous);
    previous = line.size();
  }
}

TEST(SvgFlatten, QuadraticWithinTolerance) {
  toolpath::Drawing d = Parse(R"(<path d="M0 0 Q50 100 100 0"/>)");
  auto curve = [](double t) {
    double u = 1 - t;
    return 2 * u * t * glm::dvec2(50, 100) + t * t * glm::dvec2(100, 0);
  };
  std::vector<glm::dvec2> line = Points(d, 0);
  EXPECT_LE(MaxDeviation(curve, line), 0.01);
  // Exact: h^2/8 * |B''| = tol with |B''| = 400 gives 1/h = 71.
  EXPECT_LE(line.size(), 74u);
}

TEST(SvgFlatten, ArcsPickTheRightCentreWithinTolerance) {
  // From (0,-10) to (10,0) radius 10: the small arc with sweep 0 turns about
  // (10,-10); the large one with sweep 0 about (0,0); sweep 1 small about (0,0).
  toolpath::Drawing d =
      Parse(R"(<path d="M0 -10 A10 10 0 0 0 10 0"/><path d="M0 -10 A10 10 0 1 0 10 0"/>
      <path d="M0 -10 A10 10 0 0 1 10 0"/><path d="M0 0 A1 1 0 0 1 10 0"/>)",
            R"(width="100mm" height="100mm" viewBox="-50 -50 100 100")");
  ASSERT_EQ(d.lines.size(), 4u);
  const glm::dvec2 off(50, 50);  // viewBox origin
  struct Case {
    glm::dvec2 centre;
    double r, sweptRad;
  } cases[] = {{{10, -10}, 10, std::numbers::pi / 2},
               {{0, 0}, 10, 1.5 * std::numbers::pi},
               {{0, 0}, 10, std::numbers::pi / 2},
               {{5, 0}, 5, std::numbers::pi}};  // radii too small are scaled up
  for (size_t i = 0; i < 4; ++i) {
    std::vector<glm::dvec2> line = Points(d, i);
    const Case& c = cases[i];
    for (glm::dvec2 p : line) EXPECT_NEAR(glm::length(p - off - c.centre), c.r, 1e-9) << i;
    for (size_t k = 0; k + 1 < line.size(); ++k)
      EXPECT_GE(glm::length(0.5 * (line[k] + line[k + 1]) - off - c.centre), c.r - 0.01) << i;
    // Few points: a circle needs c.swept / (2 acos(1 - tol / r)) chords.
    double needed = c.sweptRad / (2 * std::acos(1 - 0.01 / c.r));
    EXPECT_LE(line.size(), static_cast<size_t>(std::ceil(needed)) + 1) << i;
  }
  // The small arc about (10,-10) bulges towards the origin: its middle is
  // near (10 - 5 sqrt 2, -10 + 5 sqrt 2).
  std::vector<glm::dvec2> small = Points(d, 0);
  glm::dvec2 mid = small[small.size() / 2] - off;
  EXPECT_NEAR(mid.x, 10 - 5 * std::sqrt(2.0), 0.6);
  EXPECT_NEAR(mid.y, -10 + 5 * std::sqrt(2.0), 0.6);
}

TEST(SvgFlatten, RotatedArcUnderNonUniformScaleWithinTolerance) {
  // Half of an ellipse rotated by 30 degrees, from parameter 0 to pi, under
  // scale(3 1): the tolerance holds on the page, after the transform.
  const double phi = std::numbers::pi / 6;
  auto ellipse = [&](double th) {
    glm::dvec2 q(10 * std::cos(th), 5 * std::sin(th));
    glm::dvec2 r(std::cos(phi) * q.x - std::sin(phi) * q.y,
                 std::sin(phi) * q.x + std::cos(phi) * q.y);
    return glm::dvec2(3 * r.x + 50, r.y + 50);
  };
  toolpath::Drawing d = Parse(
      R"~(<g transform="scale(3 1)"><path d="M8.660254037844386 5 A10 5 30 0 1 -8.660254037844386 -5"/></g>)~",
      R"~(width="100mm" height="100mm" viewBox="-50 -50 100 100")~");
  std::vector<glm::dvec2> line = Points(d, 0);
  EXPECT_NEAR(glm::length(ellipse(0) - line.front()), 0, 1e-9);
  EXPECT_NEAR(glm::length(ellipse(std::numbers::pi) - line.back()), 0, 1e-9);
  EXPECT_LE(MaxDeviation([&](double t) { return ellipse(std::numbers::pi * t); }, line), 0.01);
  for (glm::dvec2 p : line) {  // every vertex on the ellipse
    glm::dvec2 r((p.x - 50) / 3, p.y - 50);
    glm::dvec2 q(std::cos(phi) * r.x + std::sin(phi) * r.y,
                 -std::sin(phi) * r.x + std::cos(phi) * r.y);
    EXPECT_NEAR(glm::length(q / glm::dvec2(10, 5)), 1, 1e-9);
  }
}

TEST(SvgShapes, LinePolylinePolygonRect) {
  toolpath::Drawing d = Parse(R"~(<line x1="1" y1="2" x2="3" y2="4"/>
      <polyline points="0,0 1,0 1,1"/><polygon points="5 5, 6 5 6 6"/>
      <rect x="10" y="20" width="30" height="40"/><rect width="0" height="5"/>)~");
  ASSERT_EQ(d.lines.size(), 4u);
  ExpectPoints(Points(d, 0), {{1, 2}, {3, 4}});
  ExpectPoints(Points(d, 1), {{0, 0}, {1, 0}, {1, 1}});
  ExpectPoints(Points(d, 2), {{5, 5}, {6, 5}, {6, 6}, {5, 5}});
  ExpectPoints(Points(d, 3), {{10, 20}, {40, 20}, {40, 60}, {10, 60}, {10, 20}});
}

TEST(SvgShapes, RoundedRectCircleEllipse) {
  toolpath::Drawing d = Parse(R"~(<rect x="10" y="10" width="40" height="20" rx="5"/>
      <circle cx="50" cy="50" r="20"/><ellipse cx="20" cy="70" rx="10" ry="4"/>
      <rect x="0" y="0" width="10" height="10" ry="50"/>)~");
  ASSERT_EQ(d.lines.size(), 4u);
  std::vector<glm::dvec2> rr = Points(d, 0);
  EXPECT_EQ(rr.front(), glm::dvec2(15, 10));
  EXPECT_EQ(rr.back(), glm::dvec2(15, 10));
  for (glm::dvec2 p : rr) {  // on the outline: 5 from the inner rectangle
    glm::dvec2 c(std::clamp(p.x, 15.0, 45.0), std::clamp(p.y, 15.0, 25.0));
    EXPECT_NEAR(glm::length(p - c), 5, 1e-9) << p.x << "," << p.y;
  }
  std::vector<glm::dvec2> circle = Points(d, 1);
  EXPECT_EQ(circle.front(), glm::dvec2(70, 50));
  EXPECT_EQ(circle.back(), glm::dvec2(70, 50));
  for (glm::dvec2 p : circle) EXPECT_NEAR(glm::length(p - glm::dvec2(50, 50)), 20, 1e-9);
  auto exact = [](double t) {
    return glm::dvec2(50 + 20 * std::cos(2 * std::numbers::pi * t),
                      50 + 20 * std::sin(2 * std::numbers::pi * t));
  };
  EXPECT_LE(MaxDeviation(exact, circle), 0.01);
  EXPECT_LE(circle.size(),
            static_cast<size_t>(2 * std::numbers::pi / (2 * std::acos(1 - 0.01 / 20))) + 2);
  for (glm::dvec2 p : Points(d, 2)) {
    glm::dvec2 q = (p - glm::dvec2(20, 70)) / glm::dvec2(10, 4);
    EXPECT_NEAR(glm::length(q), 1, 1e-9);
  }
  // ry alone sets rx too, both clamped to half the size: a circle of radius 5.
  for (glm::dvec2 p : Points(d, 3)) EXPECT_NEAR(glm::length(p - glm::dvec2(5, 5)), 5, 1e-9);
}

TEST(SvgTransform, RotateAboutCentreInNestedGroups) {
  // rotate(90 5 5) turns (6,5) to (5,6); the outer translate adds (10,20).
  toolpath::Drawing d = Parse(R"~(<g transform="translate(10 20)"><g transform="rotate(90 5 5)">
      <line x1="5" y1="5" x2="6" y2="5"/><path transform="scale(2)" d="M1 0 L2 0"/></g></g>)~");
  ASSERT_EQ(d.lines.size(), 2u);
  ExpectPoints(Points(d, 0), {{15, 25}, {15, 26}});
  // scale(2) first: (2,0),(4,0); rotated about (5,5): (10,2),(10,4); translated.
  ExpectPoints(Points(d, 1), {{20, 22}, {20, 24}});
}

TEST(SvgTransform, ListsMatrixAndSkews) {
  toolpath::Drawing d =
      Parse(R"~(<line transform="translate(1,1) scale(2)" x1="1" y1="1" x2="2" y2="1"/>
      <line transform="matrix(1 2 3 4 5 6)" x1="1" y1="1" x2="0" y2="0"/>
      <line transform="skewX(45)" x1="0" y1="10" x2="0" y2="0"/>
      <line transform="skewY(45)translate(1)" x1="10" y1="0" x2="0" y2="0"/>
      <line transform="rotate(-90)" x1="1" y1="0" x2="0" y2="0"/>)~");
  ASSERT_EQ(d.lines.size(), 5u);
  ExpectPoints(Points(d, 0), {{3, 3}, {5, 3}});
  ExpectPoints(Points(d, 1), {{9, 12}, {5, 6}});
  ExpectPoints(Points(d, 2), {{10, 10}, {0, 0}});
  ExpectPoints(Points(d, 3), {{11, 11}, {1, 1}});
  ExpectPoints(Points(d, 4), {{0, -1}, {0, 0}});
}

TEST(SvgPage, UnitsWithoutViewBox) {
  struct Case {
    const char* w;
    double mm;
  } cases[] = {{"2in", 50.8}, {"10cm", 100}, {"72pt", 25.4},   {"96px", 25.4},
               {"96", 25.4},  {"6pc", 25.4}, {"12.5mm", 12.5}, {" 1e1mm ", 10}};
  for (const Case& c : cases) {
    toolpath::Drawing d = Parse(R"~(<line x1="0" y1="0" x2="96" y2="48"/>)~",
                                std::string("width=\"") + c.w + "\" height=\"" + c.w + "\"");
    EXPECT_NEAR(d.pageWidthMm, c.mm, 1e-12) << c.w;
    EXPECT_NEAR(d.pageHeightMm, c.mm, 1e-12) << c.w;
    // Without a viewBox the user unit is the CSS pixel.
    ExpectPoints(Points(d, 0), {{0, 0}, {25.4, 12.7}}, 1e-12);
  }
}

TEST(SvgPage, ViewBoxAndPreserveAspectRatio) {
  const std::string line = R"~(<line x1="0" y1="0" x2="10" y2="10"/>)~";
  const std::string page = R"~(width="100mm" height="50mm" viewBox="0 0 10 10")~";
  auto at = [&](const std::string& par) { return Points(Parse(line, page + par), 0); };
  // meet: scale 5, centred horizontally.
  ExpectPoints(at(""), {{25, 0}, {75, 50}});
  ExpectPoints(at(R"~( preserveAspectRatio="xMinYMax")~"), {{0, 0}, {50, 50}});
  ExpectPoints(at(R"~( preserveAspectRatio="xMaxYMin meet")~"), {{50, 0}, {100, 50}});
  // slice: scale 10, centred vertically.
  ExpectPoints(at(R"~( preserveAspectRatio="xMidYMid slice")~"), {{0, -25}, {100, 75}});
  ExpectPoints(at(R"~( preserveAspectRatio="none")~"), {{0, 0}, {100, 50}});
  // An offset viewBox; a page from the viewBox alone (in pixels) or from one side.
  ExpectPoints(Points(Parse(line, R"~(width="10mm" height="10mm" viewBox="-5,-5,10,10")~"), 0),
               {{5, 5}, {15, 15}});
  toolpath::Drawing px = Parse(line, R"~(viewBox="0 0 96 48")~");
  EXPECT_NEAR(px.pageWidthMm, 25.4, 1e-12);
  EXPECT_NEAR(px.pageHeightMm, 12.7, 1e-12);
  toolpath::Drawing side = Parse(line, R"~(width="20mm" viewBox="0 0 10 5")~");
  EXPECT_NEAR(side.pageHeightMm, 10, 1e-12);
  ExpectPoints(Points(side, 0), {{0, 0}, {20, 20}});
  // A nested <svg> is a viewport of its own.
  toolpath::Drawing nested = Parse(
      R"~(<svg x="10" y="10" width="20" height="20" viewBox="0 0 2 2"><line x2="1" y2="1"/></svg>)~");
  ExpectPoints(Points(nested, 0), {{10, 10}, {20, 20}});
}

TEST(SvgWidth, InheritedStyledAndScaled) {
  toolpath::Drawing d = Parse(R"~(<g stroke-width="2"><g transform="scale(3)"><line x2="1"/></g>
      <line x2="1" style="fill:none; stroke-width : 0.5 !important"/>
      <line x2="1" stroke-width="4" style="stroke:#000;stroke-width:0.25"/>
      <line x2="1" transform="scale(2 8)"/></g>
      <line x2="1"/><line x2="1" stroke-width="1in"/>)~");
  ASSERT_EQ(d.lines.size(), 6u);
  EXPECT_FLOAT_EQ(d.widthMm[d.lines[0].first], 6.0f);   // inherited length, scaled by 3
  EXPECT_FLOAT_EQ(d.widthMm[d.lines[1].first], 0.5f);   // style over inheritance
  EXPECT_FLOAT_EQ(d.widthMm[d.lines[2].first], 0.25f);  // style over the attribute
  EXPECT_FLOAT_EQ(d.widthMm[d.lines[3].first], 8.0f);   // 2 * sqrt(2 * 8)
  EXPECT_FLOAT_EQ(d.widthMm[d.lines[4].first], 0.3f);   // the default
  // 1in is 96 user units, here 96 mm: CSS units are in user space.
  EXPECT_FLOAT_EQ(d.widthMm[d.lines[5].first], 96.0f);
  for (const toolpath::Drawing::Line& l : d.lines)
    for (uint32_t k = l.first; k < l.first + l.count; ++k)
      EXPECT_EQ(d.widthMm[k], d.widthMm[l.first]);
  // In pixel user units 1mm of stroke width is 1 mm on the page.
  toolpath::Drawing px =
      Parse(R"~(<line x2="96" style="stroke-width:1mm"/>)~", R"~(width="96" height="96")~");
  EXPECT_NEAR(px.widthMm[0], 1.0f, 1e-6);
  toolpath::SvgReadOptions o;
  o.defaultWidthMm = 0.5;
  EXPECT_FLOAT_EQ(Parse(R"~(<line x2="1"/>)~", kMmPage, o).widthMm[0], 0.5f);
}

TEST(SvgSkip, HiddenNoStrokeAndNonDrawingElements) {
  testing::internal::CaptureStderr();
  toolpath::Drawing d = Parse(R"~(
      <line x2="1" stroke="none"/>
      <g style="display:none"><line x2="2"/></g>
      <line x2="3" display="none"/>
      <g visibility="hidden"><line x2="4"/><line x2="5" visibility="visible"/></g>
      <g stroke="none"><line x2="6"/><line x2="7" stroke="red"/></g>
      <defs><line id="d" x2="8"/></defs>
      <clipPath><line x2="9"/></clipPath><mask><line x2="9"/></mask>
      <symbol id="s"><line x2="10"/></symbol><metadata><line x2="9"/></metadata>
      <title>t</title><text x="1">hello <tspan>x</tspan></text><text>again</text>
      <use href="#d" x="1" y="2"/><use xlink:href="#s" transform="translate(0 5)"/>
      <use href="other.svg#x"/><use href="#other"/>)~");
  std::string err = testing::internal::GetCapturedStderr();
  std::vector<double> ends;
  for (size_t i = 0; i < d.lines.size(); ++i) ends.push_back(Points(d, i).back().x);
  EXPECT_EQ(ends, (std::vector<double>{5, 7, 9, 10}));
  ExpectPoints(Points(d, 2), {{1, 2}, {9, 2}});  // use of a defs element, moved by x, y
  ExpectPoints(Points(d, 3), {{0, 5}, {10, 5}});
  EXPECT_NE(err.find("t.svg: warning: text is not plotted"), std::string::npos) << err;
  EXPECT_EQ(err.find("text is not plotted"), err.rfind("text is not plotted")) << "warned once";
  EXPECT_NE(err.find("<use>"), std::string::npos) << err;
}

TEST(SvgLayers, TopLevelInkscapeLayersAndDefault) {
  toolpath::Drawing d = Parse(
      R"~(
      <g inkscape:groupmode="layer" inkscape:label="first &amp; best" id="l1"><line x2="1"/>
        <g inkscape:groupmode="layer" inkscape:label="sub"><line x2="2"/></g></g>
      <line x2="3"/>
      <g inkscape:groupmode="layer" id="second"><line x2="4"/></g>
      <g inkscape:groupmode="layer" inkscape:label="empty"/>
      <g><g inkscape:groupmode="layer" inkscape:label="nested"><line x2="5"/></g></g>
      <g inkscape:groupmode="layer" inkscape:label="off" style="display:none"><line x2="6"/></g>
      <g inkscape:groupmode="layer" inkscape:label="first &amp; best"><line x2="7"/></g>)~",
      std::string(kMmPage) + R"~( xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape")~");
  EXPECT_EQ(d.layers, (std::vector<std::string>{"first & best", "default", "second", "empty"}));
  std::vector<int> layers;
  for (const toolpath::Drawing::Line& l : d.lines) layers.push_back(l.layer);
  EXPECT_EQ(layers, (std::vector<int>{0, 0, 1, 2, 1, 0}));
}

// Two layers as render/lines/stroke_io.cc EncodeSvg writes them.
constexpr const char* kRendererSvg = R"~(<?xml version="1.0" encoding="UTF-8"?>
<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" width="112.889mm" height="70.556mm" viewBox="0 0 112.889 70.556">
<title>fig13 &amp; friends</title>
<g inkscape:groupmode="layer" inkscape:label="form-lines" id="layer-form-lines" fill="none" stroke="#000" stroke-linecap="round" stroke-linejoin="round">
<polyline stroke-width="0.3528" points="3.147,68.973 3.783,69.43"/>
<polyline stroke-width="0.441" points="3.783,69.43 4.516,69.826 5.155,70.336 5.266,70.554"/>
<polyline stroke-width="0.5292" points="5.049,69.496 5.855,70.126 6.394,70.555 6.394,70.555"/>
</g>
<g inkscape:groupmode="layer" inkscape:label="silhouettes" id="layer-silhouettes" fill="none" stroke="#000" stroke-linecap="round" stroke-linejoin="round">
<polyline stroke-width="1.0584" points="0,0 112.889,70.556 -0.001,1e-3"/>
</g>
</svg>
)~";

TEST(SvgRenderer, ReadsItsOwnSvgExactly) {
  toolpath::Drawing d = toolpath::ParseSvgDrawing(kRendererSvg, "fig13.svg");
  EXPECT_EQ(d.pageWidthMm, 112.889);
  EXPECT_EQ(d.pageHeightMm, 70.556);
  EXPECT_EQ(d.layers, (std::vector<std::string>{"form-lines", "silhouettes"}));
  ASSERT_EQ(d.lines.size(), 4u);
  EXPECT_EQ(Points(d, 0), (std::vector<glm::dvec2>{{3.147, 68.973}, {3.783, 69.43}}));
  EXPECT_EQ(Points(d, 2), (std::vector<glm::dvec2>{
                              {5.049, 69.496}, {5.855, 70.126}, {6.394, 70.555}, {6.394, 70.555}}));
  EXPECT_EQ(Points(d, 3), (std::vector<glm::dvec2>{{0, 0}, {112.889, 70.556}, {-0.001, 0.001}}));
  const float widths[] = {0.3528f, 0.441f, 0.5292f, 1.0584f};
  const uint16_t layers[] = {0, 0, 0, 1};
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(d.lines[i].layer, layers[i]);
    EXPECT_EQ(d.widthMm[d.lines[i].first], widths[i]);
  }
  EXPECT_EQ(d.SegmentCount(), 1u + 3u + 3u + 2u);
}

// The golden renderer output read back polyline by polyline, against a plain
// scan of its text.
TEST(SvgRenderer, ReadsTheGoldenDrawingExactly) {
  const std::string path = std::string(PENRELIEF_SOURCE_DIR) + "/tests/golden/fig13_320x200.svg";
  toolpath::Drawing d = toolpath::ReadSvgDrawing(path);
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const std::string widthKey = "<polyline stroke-width=\"", pointsKey = "points=\"";
  const size_t silhouettes = text.find("layer-silhouettes");
  size_t line = 0, pos = 0;
  for (;;) {
    size_t at = text.find(widthKey, pos);
    if (at == std::string::npos) break;
    const uint16_t layer = at > silhouettes ? 1 : 0;
    at += widthKey.size();
    size_t q = text.find('"', at);
    float width = std::stof(text.substr(at, q - at));
    size_t p0 = text.find(pointsKey, q) + pointsKey.size(), p1 = text.find('"', p0);
    std::istringstream pts(text.substr(p0, p1 - p0));
    std::vector<glm::dvec2> want;
    std::string pair;
    while (pts >> pair) {
      size_t comma = pair.find(',');
      want.emplace_back(std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1)));
    }
    ASSERT_LT(line, d.lines.size());
    ASSERT_EQ(Points(d, line), want) << "polyline " << line;
    EXPECT_EQ(d.widthMm[d.lines[line].first], width) << "polyline " << line;
    EXPECT_EQ(d.lines[line].layer, layer) << "polyline " << line;
    ++line;
    pos = p1;
  }
  EXPECT_GT(line, 100u);
  EXPECT_EQ(line, d.lines.size());
  EXPECT_EQ(d.layers, (std::vector<std::string>{"form-lines", "silhouettes"}));
}

TEST(SvgXml, CommentsCdataDoctypeEntitiesQuotes) {
  toolpath::Drawing d = toolpath::ParseSvgDrawing(R"~(<?xml version="1.0"?>
<!-- a comment with <svg> inside -->
<!DOCTYPE svg PUBLIC "-//W3C//DTD SVG 1.1//EN" "http://www.w3.org/Graphics/SVG/1.1/DTD/svg11.dtd" [
  <!ENTITY ns_svg "http://www.w3.org/2000/svg">
  <!ENTITY w "20mm">
]>
<svg xmlns="&ns_svg;" width='&w;' height="10mm" viewBox='0 0 20 10'>
  <style><![CDATA[ .a > b { stroke: red } ]]></style>
  <?app instruction?>
  <svg:path xmlns:svg="http://www.w3.org/2000/svg" d="M&#49; 2 L&#x33;
     4"/>
  <g>  <!-- <line x2="9"/> -->  </g>
</svg>
<!-- trailing -->
)~",
                                                  "x.svg");
  EXPECT_EQ(d.pageWidthMm, 20);
  ASSERT_EQ(d.lines.size(), 1u);
  ExpectPoints(Points(d, 0), {{1, 2}, {3, 4}});
}

TEST(SvgErrors, MalformedInputNamesFileLineAndWhat) {
  struct Case {
    const char* text;
    const char* want;
  } cases[] = {
      {"<svg width=\"1\" height=\"1\">\n<g>\n<line x2=\"1\"/>\n</svg>",
       "t.svg:4: </svg> does not close the element open there"},
      {"<svg width=\"1\" height=\"1\">\n<g>\n", "t.svg:2: an element is not closed before the end"},
      {"<svg width=\"1\" height=\"1\">\n<line x2=\"1\"", "t.svg:2: malformed"},
      {"<svg width=\"1\" height=\"1\">\n\n<path d=\"M 10 x\"/></svg>",
       "t.svg:3: <path> d: expected a number for 'M' at \"x\""},
      {"<svg width=\"1\" height=\"1\"><path d=\"M1 1\nL2 2 L 3\"/></svg>",
       "t.svg:2: <path> d: expected a number for 'L' at the end"},
      {"<svg width=\"1\" height=\"1\"><path d=\"L 1 2\"/></svg>",
       "t.svg:1: <path> d: path data must begin with a moveto"},
      {"<svg width=\"1\" height=\"1\"><path d=\"10 20\"/></svg>",
       "path data must begin with a moveto"},
      {"<svg width=\"1\" height=\"1\"><path d=\"M1 1 K 2\"/></svg>", "unknown path command 'K'"},
      {"<svg width=\"1\" height=\"1\"><path d=\"M1 1 Z 2\"/></svg>", "a number after closepath"},
      {"<svg width=\"1\" height=\"1\"><path d=\"M0 0 A1 1 0 2 0 1 1\"/></svg>",
       "expected an arc flag"},
      {"<svg width=\"1\" height=\"1\"><polyline points=\"1 2 3\"/></svg>",
       "<polyline> points: expected a y coordinate"},
      {"<svg width=\"1\" height=\"1\"><line x1=\"1q\"/></svg>", "<line> x1: bad length"},
      {"<svg width=\"1\" height=\"1\"><g transform=\"rotate(1 2)\"/></svg>",
       "wrong number of arguments to rotate"},
      {"<svg width=\"1\" height=\"1\"><g transform=\"spin(1)\"/></svg>",
       "unknown transform function spin"},
      {"<svg width=\"1\" height=\"1\"><g stroke-width=\"thick\"/></svg>",
       "bad stroke-width \"thick\""},
      {"<svg width=\"1km\" height=\"1\"/>", "unknown unit \"km\""},
      {"<svg/>", "t.svg:1: no page size"},
      {"<html/>", "the root element is <html>, not <svg>"},
      {"", "no root element"},
      {"<svg width=1 height=\"1\"/>", "t.svg:1: malformed attribute (values must be quoted)"},
      {"<svg width=\"1\" width=\"2\"/>", "duplicate attribute width"},
      {"<svg width=\"&nbsp;\"/>", "unknown entity &nbsp;"},
      {"<svg width=\"1\" height=\"1\"/><svg/>", "a second root element"},
      {"<svg width=\"1\" height=\"1\"><!-- open </svg>",
       "t.svg:1: unterminated or malformed comment"},
      {"<svg width=\"1\" height=\"1\"></g></svg>",
       "t.svg:1: </g> does not close the element open there"},
      {"<svg width=\"1\" height=\"1\" viewBox=\"0 0 1\"/>", "viewBox: expected four numbers"},
      {"<svg width=\"1\" height=\"1\"><use id=\"u\" href=\"#u\"/></svg>", "nest too deep"},
  };
  for (const Case& c : cases) {
    std::string msg = ErrorOf([&] { toolpath::ParseSvgDrawing(c.text, "t.svg"); });
    EXPECT_NE(msg.find("t.svg:"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.want), std::string::npos) << "got: " << msg << "\nwant: " << c.want;
  }
}

TEST(SvgErrors, MissingFileNamesIt) {
  std::string msg = ErrorOf([] { toolpath::ReadSvgDrawing("/nonexistent/plot.svg"); });
  EXPECT_NE(msg.find("/nonexistent/plot.svg"), std::string::npos) << msg;
}

TEST(SvgDrawing, AddIgnoresShortLinesAndCountsSegments) {
  toolpath::Drawing d;
  d.Add(0, {{0, 0}}, 1.0f);
  d.Add(1, {{0, 0}, {1, 0}, {2, 0}}, 0.5f);
  d.Add(0, {{5, 5}, {6, 6}}, 0.25f);
  ASSERT_EQ(d.lines.size(), 2u);
  EXPECT_EQ(d.lines[1].first, 3u);
  EXPECT_EQ(d.lines[0].layer, 1);
  EXPECT_EQ(d.pts.size(), d.widthMm.size());
  EXPECT_EQ(d.widthMm, (std::vector<float>{0.5f, 0.5f, 0.5f, 0.25f, 0.25f}));
  EXPECT_EQ(d.SegmentCount(), 3u);
}

}  // namespace
}  // namespace penrelief
