// Arcs as GRBL draws them (mc_arc: $12 chords, N_ARC_CORRECTION) and GRBL's one
// time model (motion, G4 dwells, the $1 stop delay after every full stop),
// against analytic circles and formulas.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "firmware_host/estimate.h"
#include "simulator/simulator.h"

namespace penrelief::sim {
namespace {

// Seconds for a move of `d` from rest to rest at rate `v`, acceleration `a`.
double Trapezoid(double d, double v, double a) {
  return d <= v * v / a ? 2 * std::sqrt(d / a) : d / v + v / a;
}

void RunJob(Simulator& sim, const std::string& job) {
  sim.HostWrite(reinterpret_cast<const uint8_t*>(job.data()), job.size());
  for (int i = 0; i < 2000; ++i) sim.Advance(0.05);
}

// Inked pixels against the analytic circle: every one within $12 + half the pen
// width (plus half a pixel diagonal for the raster) of the circle, and every
// point of the circle inked within a pixel.
void ExpectCirclesInked(const Simulator& sim, const SimConfig& c, const double (*circles)[3], int n,
                        double tol) {
  const std::vector<uint8_t>& px = sim.Canvas();
  const int w = sim.CanvasWidthPx(), h = sim.CanvasHeightPx();
  const double ppm = c.canvasPxPerMm, halfPixel = 0.5 * std::sqrt(2.0) / ppm;
  double worst = 0;
  int64_t inked = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (px[static_cast<size_t>(y) * w + x] > 127) continue;
      ++inked;
      double d = 1e9;
      for (int k = 0; k < n; ++k) {
        double acx, acy;
        MachineToAreaMm(c, circles[k][0], circles[k][1], acx, acy);
        d = std::fmin(
            d, std::fabs(std::hypot((x + 0.5) / ppm - acx, (y + 0.5) / ppm - acy) - circles[k][2]));
      }
      worst = std::fmax(worst, d);
    }
  EXPECT_GT(inked, 0);
  EXPECT_LE(worst, tol + c.penWidthMm / 2 + halfPixel) << "tolerance " << tol;
  int missing = 0;
  for (int k = 0; k < n; ++k) {
    double acx, acy, r = circles[k][2];
    MachineToAreaMm(c, circles[k][0], circles[k][1], acx, acy);
    for (int j = 0; j < 3600; ++j) {
      double t = 2 * std::numbers::pi * j / 3600, ax = acx + r * std::cos(t),
             ay = acy + r * std::sin(t);
      int ix = static_cast<int>(ax * ppm), iy = static_cast<int>(ay * ppm);
      bool found = false;
      for (int dy = -1; dy <= 1 && !found; ++dy)
        for (int dx = -1; dx <= 1 && !found; ++dx) {
          int x = ix + dx, y = iy + dy;
          found = x >= 0 && y >= 0 && x < w && y < h && px[static_cast<size_t>(y) * w + x] <= 127;
        }
      missing += !found;
    }
  }
  EXPECT_EQ(missing, 0) << "tolerance " << tol;
  ::testing::Test::RecordProperty("worst_mm_tol" + std::to_string(tol), std::to_string(worst));
}

TEST(Arcs, InkedCirclesStayWithinTheArcTolerancePlusHalfAPen) {
  for (double tol : {0.002, 0.1}) {
    SimConfig c;
    c.firmware.arcToleranceMm = tol;
    Simulator sim(c);
    // A full circle in IJ form, two half circles in R form, and a G3 quarter
    // pair, all pen down.
    char job[512];
    std::snprintf(job, sizeof job,
                  "$12=%g\nG21G90\nG0X70Y100\nM3S1000\nG2X70Y100I30J0F3000\nM5\n"
                  "G0X160Y200\nM3S1000\nG3X100Y200R30\nG3X160Y200R30\nM5\nG0X0Y0\n",
                  tol);
    RunJob(sim, job);
    EXPECT_EQ(sim.Report().errorReplies, 0);
    const double circles[][3] = {{100, 100, 30}, {130, 200, 30}};
    ExpectCirclesInked(sim, c, circles, 2, tol);
  }
}

TEST(Arcs, ChordsAreGrblsSegmentsAndEndOnTheTarget) {
  SimConfig c;
  Simulator sim(c);
  RunJob(sim, "G0X70Y100\nM3S1000\nG2X130Y100I30J0F3000\nM5\n");
  ASSERT_EQ(sim.Trace().size(), 1u);
  const TracePolyline& p = sim.Trace()[0];
  // mc_arc: floor(|0.5 angle r| / sqrt(tol (2r - tol))) segments for half a turn.
  const double r = 30, tol = 0.002;
  int segments =
      static_cast<int>(std::floor(0.5 * std::numbers::pi * r / std::sqrt(tol * (2 * r - tol))));
  // The trace merges chords that whole-step rounding made collinear, so it
  // has at most that many; every vertex is on the circle to a step.
  EXPECT_LE(static_cast<int>(p.x.size()) - 1, segments);
  EXPECT_GE(static_cast<int>(p.x.size()) - 1, segments * 8 / 10);
  for (size_t i = 0; i < p.x.size(); ++i)
    EXPECT_NEAR(std::hypot(p.x[i] - 100, p.y[i] - 100), r, 1.0 / 80) << i;
  EXPECT_NEAR(p.x.back(), 130, 1e-9);
  EXPECT_NEAR(p.y.back(), 100, 1e-9);
}

TEST(Arcs, RadiusArcWhoseEndIsOverItsStartIsAnInvalidTarget) {
  // A helix in R form that ends above its start: R gives no centre (GRBL
  // divides by zero and plans NaN chords), so it is error:33 and the
  // estimate ends in a few steps (found by fuzz_gcode_job).
  fw::Settings s;
  const std::string job = "G21 G90\nG1 X86.959 Y71.459 F3000\nG3 Z80 R59 Y71.459\n";
  fw::EstimateResult e = fw::EstimateProgram(s, job.data(), job.size());
  EXPECT_EQ(e.errorLine, 3);
  EXPECT_EQ(e.errorCode, 33);
  EXPECT_LT(e.clockSteps, 100);
}

TEST(TimeModel, ZeroAccelerationOrRateLeavesTheMoveOutInAFewSteps) {
  // $120=0 (or $110=0): no speed can be reached, GRBL would sit on the block
  // for ever; the estimate stepped it for ever (found by fuzz_gcode_job).
  for (const char* setting : {"$120=0\n", "$110=0\n"}) {
    fw::Settings s;
    const std::string job = std::string(setting) + "G1 X10 F3000\nG1 Y10\n";
    fw::EstimateResult e = fw::EstimateProgram(s, job.data(), job.size());
    EXPECT_EQ(e.errorCode, 0) << setting;
    EXPECT_LT(e.clockSteps, 100) << setting;
  }
}

TEST(Arcs, TimingMatchesThePlannerFormula) {
  // The chords meet at a few thousandths of a radian, so the look-ahead keeps
  // the feed through every junction: one trapezoid over the polygon's length,
  // then GRBL's $1 stop delay.
  fw::Settings s;
  const double r = 30, tol = s.arcToleranceMm, v = 3000.0 / 60, a = 1000;
  int n = static_cast<int>(std::floor(std::numbers::pi * r / std::sqrt(tol * (2 * r - tol))));
  double theta = 2 * std::numbers::pi / n, length = n * 2 * r * std::sin(theta / 2);
  const std::string job = "G0X70Y100\nG4P0\nG2X70Y100I30J0F3000\n";
  fw::EstimateResult e = fw::EstimateProgram(s, job.data(), job.size());
  ASSERT_EQ(e.errorCode, 0);
  // Time the arc alone: from the dwell's end (the G0 is over) to idle.
  const std::string before = "G0X70Y100\nG4P0\n";
  fw::EstimateResult b = fw::EstimateProgram(s, before.data(), before.size());
  double arcSeconds = e.seconds - b.seconds;
  double formula = Trapezoid(length, v, a) + s.stepIdleDelayMs / 1000.0;
  EXPECT_LT(std::fabs(arcSeconds - formula) / formula, 1e-3) << arcSeconds << " vs " << formula;
  RecordProperty("arc_seconds", std::to_string(arcSeconds));
  RecordProperty("formula_seconds", std::to_string(formula));
}

TEST(TimeModel, KnownStopsAndDwellsAddUpToTheFormula) {
  // Strokes along y at F3000 after rapids along x. The pen commands and a G4 P0
  // after each return sync the planner, so every move runs from rest to rest
  // (one trapezoid) and ends in a full stop that costs GRBL's $1 (25 ms).
  fw::Settings s;
  const double vDraw = 50, vRapid = 150, a = 1000, dwell = 0.15, stop = 0.025;
  std::string job = "G21G90\n";
  double motion = 0;
  int stops = 0, dwells = 0;
  double x = 0;
  for (int k = 1; k <= 5; ++k) {
    double nx = 20.0 * k, len = 10.0 * k;
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "G0X%.3fY0\nM3S1000\nG4P0.15\nG1Y%.3fF3000\nM5\nG4P0.15\nG0Y0\nG4P0\n", nx, len);
    job += buf;
    motion += Trapezoid(nx - x, vRapid, a) + Trapezoid(len, vDraw, a) + Trapezoid(len, vRapid, a);
    stops += 3;  // after the rapid, the stroke and the return
    dwells += 2;
    x = nx;
  }
  job += "G0X0\n";
  motion += Trapezoid(x, vRapid, a);
  stops += 1;
  const double formula = motion + dwells * dwell + stops * stop;
  fw::EstimateResult r = fw::EstimateProgram(s, job.data(), job.size());
  ASSERT_EQ(r.errorCode, 0);
  EXPECT_NEAR(r.dwellSeconds, dwells * dwell, 1e-9);
  EXPECT_NEAR(r.stopDelaySeconds, stops * stop, 1e-9);
  EXPECT_NEAR(r.seconds, formula, 1e-6);
  RecordProperty("seconds", std::to_string(r.seconds));
}

}  // namespace
}  // namespace penrelief::sim
