// The toolpath stage: chaining, simplification, multipass, ordering and
// G-code, checked on analytic strokes and seeded random line sets.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <random>
#include <thread>

#include <gtest/gtest.h>

#include "core/error.h"
#include "machine/profile.h"
#include "tests/support/drawings.h"
#include "tests/support/test_util.h"
#include "toolpath/strokes_json.h"
#include "toolpath/toolpath.h"

namespace penrelief {
namespace {

constexpr double kPt = 25.4 / 72.0;

machine::MachineProfile TestMachine() {
  machine::MachineProfile m = machine::LoadMachine(machine::DefaultMachinePath());
  return m;
}

// Points every `step` mm along each polyline.
std::vector<glm::dvec2> Resample(const std::vector<std::vector<glm::dvec2>>& lines, double step) {
  std::vector<glm::dvec2> out;
  for (const auto& l : lines)
    for (size_t i = 0; i + 1 < l.size(); ++i) {
      const double len = glm::distance(l[i], l[i + 1]);
      const int n = std::max(1, static_cast<int>(std::ceil(len / step)));
      for (int k = 0; k <= n; ++k) out.push_back(l[i] + (l[i + 1] - l[i]) * (double(k) / n));
    }
  return out;
}

double SegDist(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
  glm::dvec2 ab = b - a;
  double l2 = glm::dot(ab, ab);
  double t = l2 > 0 ? std::clamp(glm::dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
  return glm::distance(p, a + t * ab);
}

// Largest distance from a sample of `from` to the polylines `to` (brute force over a grid).
double Hausdorff1(const std::vector<glm::dvec2>& from,
                  const std::vector<std::vector<glm::dvec2>>& to) {
  double worst = 0;
  for (glm::dvec2 p : from) {
    double best = 1e300;
    for (const auto& l : to)
      for (size_t i = 0; i + 1 < l.size(); ++i) best = std::min(best, SegDist(p, l[i], l[i + 1]));
    worst = std::max(worst, best);
  }
  return worst;
}

std::vector<std::vector<glm::dvec2>> LinesOf(const toolpath::Drawing& d) {
  return test::PolylinesOf(d);
}
std::vector<std::vector<glm::dvec2>> LinesOf(const toolpath::PenPlan& p) {
  std::vector<std::vector<glm::dvec2>> out;
  for (const toolpath::PenPath& path : p.paths) out.push_back(path.pts);
  return out;
}

// Random wiggly polylines on a page, each cut into pieces that are shuffled and reversed.
toolpath::Drawing RandomDrawing(uint64_t seed, int lines, int pointsPerLine, double page,
                                float widthMm) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  toolpath::Drawing d;
  d.pageWidthMm = d.pageHeightMm = page;
  d.layers = {"lines"};
  for (int i = 0; i < lines; ++i) {
    std::vector<glm::dvec2> pts;
    glm::dvec2 p(u(rng) * page * 0.8 + page * 0.1, u(rng) * page * 0.8 + page * 0.1);
    double heading = u(rng) * 6.283;
    for (int k = 0; k < pointsPerLine; ++k) {
      pts.push_back(p);
      heading += (u(rng) - 0.5) * 0.6;
      p += glm::dvec2(std::cos(heading), std::sin(heading)) * (0.5 + u(rng));
      p = glm::clamp(p, glm::dvec2(1.0), glm::dvec2(page - 1));
    }
    d.Add(0, pts, widthMm);
  }
  return d;
}

toolpath::Drawing Cut(const toolpath::Drawing& d, uint64_t seed) {
  std::mt19937_64 rng(seed);
  toolpath::Drawing out;
  out.pageWidthMm = d.pageWidthMm;
  out.pageHeightMm = d.pageHeightMm;
  out.layers = d.layers;
  std::vector<std::vector<glm::dvec2>> pieces;
  for (const auto& l : LinesOf(d)) {
    size_t at = 0;
    while (at + 1 < l.size()) {
      size_t len = 1 + rng() % 5;
      size_t end = std::min(l.size() - 1, at + len);
      std::vector<glm::dvec2> piece(l.begin() + at, l.begin() + end + 1);
      if (rng() % 2) std::reverse(piece.begin(), piece.end());
      pieces.push_back(piece);
      at = end;
    }
  }
  std::shuffle(pieces.begin(), pieces.end(), rng);
  for (const auto& p : pieces) out.Add(0, p, d.widthMm[0]);
  return out;
}

TEST(Machine, ShippedProfilesLoad) {
  for (const char* name : {"grbl_servo_a4", "grbl_servo_a3", "grbl_z_a3"}) {
    machine::MachineProfile m =
        machine::LoadMachine(test::SourcePath(std::string("machines/") + name + ".toml"));
    EXPECT_GT(m.areaWidthMm, 100);
    EXPECT_GT(m.penWidthMm, 0);
  }
  machine::MachineProfile z = machine::LoadMachine(test::SourcePath("machines/grbl_z_a3.toml"));
  EXPECT_EQ(z.penKind, machine::PenKind::ZAxis);
  // The area's corners map to the machine's range and back.
  double mx, my, ax, ay;
  machine::AreaToMachine(z, 0, 0, mx, my);
  EXPECT_DOUBLE_EQ(mx, 0);
  EXPECT_DOUBLE_EQ(my, 0);
  machine::AreaToMachine(z, 420, 297, mx, my);
  EXPECT_DOUBLE_EQ(mx, 420);
  EXPECT_DOUBLE_EQ(my, -297);
  machine::MachineToArea(z, mx, my, ax, ay);
  EXPECT_DOUBLE_EQ(ax, 420);
  EXPECT_DOUBLE_EQ(ay, 297);
}

TEST(Machine, UnknownKeysAndRangesAreErrorsNamingTheKey) {
  test::ScratchDir dir;
  std::string base = "[area]\nwidth_mm = 200\nheight_mm = 200\n[pen]\nwidth_mm = 0.3\n";
  try {
    machine::LoadMachine(dir.Write("a.toml", base + "[motion]\naccel_mm_s2 = -5\n"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("motion.accel_mm_s2"), std::string::npos) << e.what();
    EXPECT_EQ(e.exitCode(), 2);
  }
  try {
    machine::LoadMachine(dir.Write("b.toml", base + "[link]\nbuad = 9600\n"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("buad"), std::string::npos) << e.what();
  }
  EXPECT_THROW(machine::LoadMachine(dir.Write("c.toml", "[area]\nwidth_mm = 200\n")), Error);
}

TEST(Place, FitCentreAndRotateOntoTheArea) {
  machine::MachineProfile m = TestMachine();  // 210 x 297, margin 10
  toolpath::Drawing d;
  d.pageWidthMm = 400;
  d.pageHeightMm = 200;
  d.Add(0, {{0, 0}, {400, 0}, {400, 200}}, 1.0f);
  // Upright: the width limits, scale 190 / 400, centred vertically.
  toolpath::Placement pl = toolpath::PlaceOnArea(d, m);
  EXPECT_NEAR(pl.scale, 190.0 / 400.0, 1e-12);
  toolpath::Drawing a = toolpath::ApplyPlacement(d, pl, m);
  EXPECT_NEAR(a.pts[0].x, 10, 1e-9);
  EXPECT_NEAR(a.pts[0].y, (297 - 200 * pl.scale) / 2, 1e-9);
  EXPECT_NEAR(a.widthMm[0], pl.scale, 1e-6) << "widths scale with the drawing";
  // Turned 90 degrees clockwise: the page's top-left corner goes to the top right.
  m.rotationDeg = 90;
  pl = toolpath::PlaceOnArea(d, m);
  EXPECT_NEAR(pl.scale, std::min(190.0 / 200.0, 277.0 / 400.0), 1e-12);
  toolpath::Drawing r = toolpath::ApplyPlacement(d, pl, m);
  EXPECT_NEAR(r.pts[0].x, 10 + 190 - (190 - 200 * pl.scale) / 2, 1e-9);
  EXPECT_NEAR(r.pts[0].y, 10 + (277 - 400 * pl.scale) / 2, 1e-9);
  EXPECT_NEAR(r.pts[1].y - r.pts[0].y, 400 * pl.scale, 1e-9) << "the page's width runs down";
  // Not centred: the drawing sits at the margins.
  m.rotationDeg = 0;
  m.center = false;
  pl = toolpath::PlaceOnArea(d, m);
  EXPECT_NEAR(pl.offsetMm.y, 10, 1e-12);
}

TEST(Chain, JoinsPiecesSharingEndpointsWithWidthsOnTheirSegments) {
  toolpath::Drawing d;
  d.pageWidthMm = d.pageHeightMm = 100;
  d.layers = {"x"};
  d.Add(0, {{10, 10}, {20, 10}}, 0.5f);
  d.Add(0, {{30, 10}, {20, 10.01}}, 0.7f);  // reversed, within the tolerance
  d.Add(0, {{30, 10}, {30, 20}}, 0.9f);
  d.Add(0, {{60, 60}, {60, 60.05}}, 0.3f);  // shorter than the minimum: dropped
  int64_t dropped = 0;
  toolpath::Drawing c = toolpath::ChainLines(d, 0.05, 0.1, &dropped);
  ASSERT_EQ(c.lines.size(), 1u);
  EXPECT_EQ(dropped, 1);
  const toolpath::Drawing::Line& l = c.lines[0];
  std::vector<glm::dvec2> pts(c.pts.begin() + l.first, c.pts.begin() + l.first + l.count);
  std::vector<float> w(c.widthMm.begin() + l.first, c.widthMm.begin() + l.first + l.count);
  EXPECT_EQ(pts.front(), glm::dvec2(10, 10)) << "chains start at a free end";
  ASSERT_EQ(pts.size(), 5u);  // (10,10) (20,10) (20,10.01) (30,10) (30,20)
  EXPECT_FLOAT_EQ(w[0], 0.5f);
  EXPECT_FLOAT_EQ(w[2], 0.7f);
  EXPECT_FLOAT_EQ(w[3], 0.9f);
}

TEST(Chain, RandomCutPiecesChainBackWithoutLosingGeometry) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    toolpath::Drawing whole = RandomDrawing(seed, 20, 30, 100, 0.3f);
    toolpath::Drawing cut = Cut(whole, seed + 100);
    toolpath::Drawing c = toolpath::ChainLines(cut, 1e-9, 0.0);
    EXPECT_LT(c.lines.size(), cut.lines.size() / 3) << "seed " << seed;
    EXPECT_LT(Hausdorff1(Resample(LinesOf(whole), 0.2), LinesOf(c)), 1e-9);
    EXPECT_LT(Hausdorff1(Resample(LinesOf(c), 0.2), LinesOf(whole)), 1e-9);
  }
}

TEST(Simplify, CollinearPointsGoWidthChangesStay) {
  toolpath::Drawing d;
  d.pageWidthMm = d.pageHeightMm = 100;
  std::vector<glm::dvec2> pts;
  for (int i = 0; i <= 20; ++i) pts.push_back({i, 0.001 * (i % 2)});
  d.Add(0, pts, 0.4f);
  for (int i = 10; i < 21; ++i) d.widthMm[i] = 0.8f;  // widths change at vertex 10
  double dev = 0;
  toolpath::Drawing s = toolpath::SimplifyLines(d, 0.075, &dev);
  ASSERT_EQ(s.lines.size(), 1u);
  ASSERT_EQ(s.pts.size(), 3u);
  EXPECT_EQ(s.pts[1], glm::dvec2(10, 0));
  EXPECT_FLOAT_EQ(s.widthMm[0], 0.4f);
  EXPECT_FLOAT_EQ(s.widthMm[1], 0.8f);
  EXPECT_LE(dev, 0.075);
}

TEST(Simplify, EveryRemovedPointStaysWithinTolerance) {
  toolpath::Drawing d = RandomDrawing(7, 30, 200, 100, 0.3f);
  double dev = 0;
  toolpath::Drawing s = toolpath::SimplifyLines(d, 0.1, &dev);
  EXPECT_LT(s.SegmentCount(), d.SegmentCount());
  EXPECT_LE(dev, 0.1);
  EXPECT_LE(Hausdorff1(Resample(LinesOf(d), 0.25), LinesOf(s)), 0.1 + 1e-9);
}

// Offsets of each pass across a straight horizontal stroke along +x at y = 0.
std::vector<double> PassOffsetsAt(const std::vector<toolpath::PenPath>& paths, double x) {
  std::vector<double> ys;
  for (const toolpath::PenPath& p : paths)
    for (size_t i = 0; i + 1 < p.pts.size(); ++i) {
      glm::dvec2 a = p.pts[i], b = p.pts[i + 1];
      if (std::fabs(a.y - b.y) > 1e-9) continue;  // a join across the stroke
      if ((a.x - x) * (b.x - x) <= 0 && a.x != b.x) ys.push_back(a.y);
    }
  std::sort(ys.begin(), ys.end());
  return ys;
}

TEST(Multipass, ThreePointStrokeIsFourPassesCoveringItsBand) {
  const double pen = 0.3, W = 3 * kPt;
  toolpath::Drawing d;
  d.pageWidthMm = d.pageHeightMm = 100;
  d.Add(0, {{10, 50}, {60, 50}}, static_cast<float>(W));
  int64_t passes = 0;
  std::vector<toolpath::PenPath> paths = toolpath::SplitIntoPasses(d, pen, &passes);
  EXPECT_EQ(passes, 4);
  ASSERT_EQ(paths.size(), 1u) << "full-length passes are one path, back and forth";
  EXPECT_EQ(paths[0].passes, 4);
  std::vector<double> ys = PassOffsetsAt(paths, 35);
  ASSERT_EQ(ys.size(), 4u);
  // The inked band [y - p/2, y + p/2] of the passes covers [-W/2, W/2] without gaps.
  EXPECT_NEAR(ys.front() - pen / 2, 50 - W / 2, pen / 2);
  EXPECT_NEAR(ys.back() + pen / 2, 50 + W / 2, pen / 2);
  EXPECT_GE(ys.front() - pen / 2, 50 - W / 2 - 1e-9);
  EXPECT_LE(ys.back() + pen / 2, 50 + W / 2 + 1e-9);
  for (size_t i = 0; i + 1 < ys.size(); ++i) EXPECT_LE(ys[i + 1] - ys[i], pen + 1e-9);
}

TEST(Multipass, TaperingStrokeDropsPassesAlongItsLength) {
  const double pen = 0.3;
  toolpath::Drawing d;
  d.pageWidthMm = d.pageHeightMm = 100;
  std::vector<glm::dvec2> pts;
  for (int i = 0; i <= 10; ++i) pts.push_back({10.0 + 5 * i, 50});
  d.Add(0, pts, 0);
  for (int i = 0; i <= 10; ++i)
    d.widthMm[i] = static_cast<float>((3.0 - 2.0 * std::min(i, 9) / 9.0) * kPt);
  std::vector<toolpath::PenPath> paths = toolpath::SplitIntoPasses(d, pen);
  std::vector<double> thick = PassOffsetsAt(paths, 12.5), thin = PassOffsetsAt(paths, 57.5);
  EXPECT_EQ(thick.size(), 4u);
  EXPECT_EQ(thin.size(), 2u);
  // Where the stroke is 1 pt the two passes span it exactly.
  ASSERT_EQ(thin.size(), 2u);
  EXPECT_NEAR(thin.back() - thin.front() + pen, 1 * kPt, 1e-6);
  // Along the length the number of passes never grows.
  size_t prev = 99;
  for (double x = 11.5; x < 60; x += 1) {
    size_t n = PassOffsetsAt(paths, x).size();
    EXPECT_LE(n, prev) << "x " << x;
    prev = n;
    std::vector<double> ys = PassOffsetsAt(paths, x);
    for (size_t i = 0; i + 1 < ys.size(); ++i) EXPECT_LE(ys[i + 1] - ys[i], pen + 1e-9);
  }
}

TEST(Multipass, PenWideStrokeIsOnePass) {
  toolpath::Drawing d;
  d.pageWidthMm = d.pageHeightMm = 100;
  d.Add(0, {{10, 50}, {60, 50}, {60, 70}}, 0.3f);
  int64_t passes = 0;
  std::vector<toolpath::PenPath> paths = toolpath::SplitIntoPasses(d, 0.3, &passes);
  ASSERT_EQ(paths.size(), 1u);
  EXPECT_EQ(passes, 1);
  EXPECT_EQ(paths[0].pts.size(), 3u);
}

TEST(Order, KeepsEveryDrawnSegmentAndShortensTravel) {
  machine::MachineProfile m = TestMachine();
  m.fit = machine::PageFit::None;
  toolpath::Drawing d = Cut(RandomDrawing(3, 60, 40, 150, 0.3f), 4);
  toolpath::ToolpathParams p;
  p.inkJoins = false;
  p.simplifyToleranceMm = 0.05;
  toolpath::ToolpathResult r = toolpath::BuildPenPlan(d, m, p);
  // Geometry: every input sample is on the plan and every plan sample on the input.
  toolpath::Placement pl = toolpath::PlaceOnArea(d, m);
  toolpath::Drawing placed = toolpath::ApplyPlacement(d, pl, m);
  EXPECT_LE(Hausdorff1(Resample(LinesOf(placed), 0.5), LinesOf(r.plan)), 0.05 + 1e-9);
  EXPECT_LE(Hausdorff1(Resample(LinesOf(r.plan), 0.5), LinesOf(placed)), 0.05 + 1e-9);
  // Chaining merged the cut pieces; ordering cut travel below greedy's and the input's.
  EXPECT_LT(r.stats.final.totals.penLifts, r.stats.input.totals.penLifts / 3);
  EXPECT_LT(r.stats.greedy.totals.penUpMm, r.stats.input.totals.penUpMm);
  EXPECT_LE(r.stats.final.totals.penUpMm, r.stats.greedy.totals.penUpMm);
  EXPECT_LE(r.stats.final.plotSeconds, r.stats.greedy.plotSeconds);
}

TEST(Order, TheImprovementIsBoundByWorkNotTime) {
  machine::MachineProfile m = TestMachine();
  m.fit = machine::PageFit::None;
  toolpath::Drawing d = RandomDrawing(5, 400, 40, 150, 0.3f);
  toolpath::ToolpathParams p;
  p.inkJoins = false;
  // No looks: the greedy order, not converged.
  p.orderPasses = 0;
  const toolpath::ToolpathResult none = toolpath::BuildPenPlan(d, m, p, true);
  EXPECT_FALSE(none.stats.improveConverged);
  EXPECT_DOUBLE_EQ(none.stats.final.totals.penUpMm, none.stats.greedy.totals.penUpMm);
  // One look a path stops before the local optimum; the default reaches it.
  p.orderPasses = 1;
  const toolpath::ToolpathResult one = toolpath::BuildPenPlan(d, m, p);
  EXPECT_FALSE(one.stats.improveConverged);
  EXPECT_LT(one.stats.final.totals.penUpMm, none.stats.final.totals.penUpMm);
  p.orderPasses = toolpath::ToolpathParams{}.orderPasses;
  const toolpath::ToolpathResult full = toolpath::BuildPenPlan(d, m, p);
  EXPECT_TRUE(full.stats.improveConverged);
  EXPECT_LE(full.stats.final.totals.penUpMm, one.stats.final.totals.penUpMm);
  // Whatever the bound, a run under load (another thread spinning) gives the same G-code.
  p.orderPasses = 1;
  std::atomic<bool> stop{false};
  std::thread busy([&] {
    volatile double x = 0;
    while (!stop) x = x + 1.0;
  });
  const toolpath::ToolpathResult loaded = toolpath::BuildPenPlan(d, m, p);
  stop = true;
  busy.join();
  EXPECT_EQ(loaded.gcode, one.gcode);
}
TEST(Order, InkJoinsOnlyCrossInkAndKeepAllGeometry) {
  machine::MachineProfile m = TestMachine();
  m.fit = machine::PageFit::None;
  // Parallel hatching 0.2 mm apart with a 0.3 mm pen: the gaps are inked, so
  // the pen may stay down from one hatch line to the next.
  toolpath::Drawing d;
  d.pageWidthMm = d.pageHeightMm = 100;
  for (int i = 0; i < 20; ++i) d.Add(0, {{20, 20 + 0.2 * i}, {60, 20 + 0.2 * i}}, 0.3f);
  // A far line that no ink reaches.
  d.Add(0, {{20, 70}, {60, 70}}, 0.3f);
  toolpath::ToolpathParams p;
  toolpath::ToolpathResult r = toolpath::BuildPenPlan(d, m, p);
  EXPECT_EQ(r.stats.final.totals.penLifts, 2);
  EXPECT_EQ(r.stats.inkJoins, 19);
  toolpath::Placement pl = toolpath::PlaceOnArea(d, m);
  toolpath::Drawing placed = toolpath::ApplyPlacement(d, pl, m);
  EXPECT_LE(Hausdorff1(Resample(LinesOf(placed), 0.5), LinesOf(r.plan)), 1e-6);
  // Every pen-down point of the plan lies on the ink of the drawing (the
  // pen's half-width from some line).
  double worst = Hausdorff1(Resample(LinesOf(r.plan), 0.05), LinesOf(placed));
  EXPECT_LE(worst, 0.15 + 1e-9);
}

TEST(Gcode, RoundTripGivesThePlansPenDownPolylines) {
  for (const char* name : {"grbl_servo_a4", "grbl_z_a3"}) {
    machine::MachineProfile m =
        machine::LoadMachine(test::SourcePath(std::string("machines/") + name + ".toml"));
    toolpath::Drawing d = RandomDrawing(11, 15, 20, 150, 0.3f);
    toolpath::ToolpathResult r = toolpath::BuildPenPlan(d, m, {});
    std::vector<std::vector<glm::dvec2>> back = toolpath::PenDownPolylines(r.gcode, m);
    ASSERT_EQ(back.size(), r.plan.paths.size()) << name;
    for (size_t i = 0; i < back.size(); ++i) {
      const auto& a = r.plan.paths[i].pts;
      ASSERT_GE(a.size(), back[i].size());
      EXPECT_LT(glm::distance(a.front(), back[i].front()), 1e-3);
      EXPECT_LT(glm::distance(a.back(), back[i].back()), 1e-3);
    }
    EXPECT_LT(Hausdorff1(Resample(back, 0.5), LinesOf(r.plan)), 1e-3);
    EXPECT_LT(Hausdorff1(Resample(LinesOf(r.plan), 0.5), back), 1e-3);
    EXPECT_LT(r.gcode.find("\nG21 G90\n"), 100u);
    EXPECT_EQ(r.gcode.substr(r.gcode.size() - 3), "M2\n");
    // Deterministic: the same drawing gives the same bytes.
    EXPECT_EQ(toolpath::BuildPenPlan(d, m, {}).gcode, r.gcode);
  }
}

TEST(Gcode, OutOfAreaJobIsRefusedNamingWhere) {
  machine::MachineProfile m = TestMachine();
  toolpath::PenPlan plan;
  plan.paths.push_back({{{10, 10}, {500, 10}}, 0, 0, 1});
  try {
    toolpath::EmitGcode(plan, m);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("X500"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("outside the drawable area"), std::string::npos);
  }
  m.fit = machine::PageFit::None;
  toolpath::Drawing big;
  big.pageWidthMm = 400;
  big.pageHeightMm = 300;
  big.Add(0, {{10, 10}, {390, 290}}, 0.3f);
  EXPECT_THROW(toolpath::PlaceOnArea(big, m), Error);
}

TEST(Gcode, EmptyDrawingOnlyLiftsThePenAndGoesHome) {
  machine::MachineProfile m = TestMachine();
  toolpath::Drawing d;
  d.pageWidthMm = d.pageHeightMm = 100;
  toolpath::ToolpathResult r = toolpath::BuildPenPlan(d, m, {});
  EXPECT_EQ(r.plan.paths.size(), 0u);
  EXPECT_EQ(r.gcode.find("G1"), std::string::npos);
  EXPECT_NE(r.gcode.find("M5"), std::string::npos);
  EXPECT_NE(r.gcode.find("G0 X0.000 Y0.000"), std::string::npos);
  EXPECT_TRUE(toolpath::PenDownPolylines(r.gcode, m).empty());
}

TEST(Chain, NeverBridgesFartherThanTheTolerance) {
  // Ends 0.04 mm apart form one cluster with an end 0.08 mm away; A may join
  // B (0.04) but never C (0.08), though C continues A straighter.
  toolpath::Drawing d;
  d.pageWidthMm = d.pageHeightMm = 100;
  d.Add(0, {{40, 50}, {50, 50}}, 0.3f);        // A
  d.Add(0, {{50.04, 55}, {50.04, 50}}, 0.3f);  // B
  d.Add(0, {{50.08, 50}, {60, 50}}, 0.3f);     // C
  toolpath::Drawing c = toolpath::ChainLines(d, 0.05, 0.0);
  for (const toolpath::Drawing::Line& l : c.lines)
    for (uint32_t k = l.first; k + 1 < l.first + l.count; ++k)
      EXPECT_FALSE(glm::distance(c.pts[k], glm::dvec2(50, 50)) < 1e-9 &&
                   glm::distance(c.pts[k + 1], glm::dvec2(50.08, 50)) < 1e-9);
  EXPECT_EQ(c.lines.size(), 2u);
}

TEST(Gcode, MachineNamesCannotInjectRealTimeCommands) {
  machine::MachineProfile m = TestMachine();
  m.name = "Plotter! ~ ? (test) \xe2\x80\x93";
  toolpath::Drawing d = RandomDrawing(5, 3, 5, 100, 0.3f);
  toolpath::ToolpathResult r = toolpath::BuildPenPlan(d, m, {});
  const std::string header = r.gcode.substr(0, r.gcode.find('\n'));
  for (char ch : header) {
    EXPECT_TRUE(ch >= 0x20 && ch < 0x7f) << header;
    EXPECT_TRUE(ch != '!' && ch != '~' && ch != '?') << header;
  }
  EXPECT_GT(r.stats.final.plotSeconds, 0);
}

TEST(Gcode, ZPenDownSurvivesRoundingToSteps) {
  machine::MachineProfile m = machine::LoadMachine(test::SourcePath("machines/grbl_z_a3.toml"));
  m.zDownMm = 0.07;  // 5.6 steps at 80/mm: the firmware stands at 0.075
  m.zStepsPerMm = 80;
  toolpath::Drawing d = RandomDrawing(6, 4, 5, 100, 0.3f);
  toolpath::ToolpathResult r = toolpath::BuildPenPlan(d, m, {});
  EXPECT_EQ(toolpath::PenDownPolylines(r.gcode, m).size(), r.plan.paths.size());
  EXPECT_GT(r.stats.final.totals.penDownMm, 0);
}

TEST(Order, GeometryBeyondThePageOrAbsurdWidthsAreRefused) {
  machine::MachineProfile m = TestMachine();
  toolpath::Drawing d;
  d.pageWidthMm = d.pageHeightMm = 100;
  d.Add(0, {{10, 10}, {1e12, 10}}, 0.3f);
  EXPECT_THROW(toolpath::BuildPenPlan(d, m, {}), Error);
  toolpath::Drawing w;
  w.pageWidthMm = w.pageHeightMm = 100;
  w.Add(0, {{10, 10}, {20, 10}}, 1e30f);
  EXPECT_THROW(toolpath::BuildPenPlan(w, m, {}), Error);
}

TEST(StrokesJson, ReadsTheRenderersDumpAndRefusesDamage) {
  const std::string json =
      "{\"page_mm\": [100, 50], \"width_unit\": \"pt\", \"strokes\": [\n"
      " {\"class\": \"silhouettes\", \"points\": [[1, 2, 1.5], [3, 4, 1.5]]},\n"
      " {\"class\": \"form-lines\", \"points\": [[5, 6, 2], [7, 8, 2], [9, 9, 2]]}]}";
  toolpath::Drawing d = toolpath::ParseStrokesJson(json, "x.json");
  ASSERT_EQ(d.lines.size(), 2u);
  EXPECT_EQ(d.layers.size(), 2u);
  EXPECT_NEAR(d.widthMm[0], 1.5 * kPt, 1e-6);
  EXPECT_EQ(d.lines[1].count, 3u);
  try {
    toolpath::ParseStrokesJson("{\"page_mm\": [100, 50],\n \"strokes\": [{\"points\": [[1, 2]]}]}",
                               "bad.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(
        std::string(e.what()).find("bad.json: strokes[0].points[0]: a point is [x, y, width]"),
        std::string::npos)
        << e.what();
  }
  EXPECT_THROW(toolpath::ParseStrokesJson("G1 X0", "g.json"), Error);
  EXPECT_THROW(toolpath::ReadStrokesJson("/nonexistent/strokes.json"), Error);
}

}  // namespace
}  // namespace penrelief
