// `penrelief plot` streams a job with G2/G3 arcs (IJ and R forms) and a jog to
// the in-process simulator; the inked canvas is the analytic circles within
// GRBL's $12 arc tolerance plus half the pen width.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/atomic_file.h"
#include "core/png_io.h"
#include "tests/support/jobs.h"

namespace penrelief {
namespace {

struct Circle {
  double cx, cy, r;  // machine mm
};

TEST(PlotArcs, CanvasMatchesTheArcs) {
  testing::Scratch dir;
  const std::string job = dir.File("arcs.gcode"), png = dir.File("ink.png");
  WriteFileAtomic(job,
                  "G21 G90\n$J=G91X5Y5F3000\nG0 X50 Y150\nM3 S1000\nG4 P0.15\n"
                  "G2 X50 Y150 I30 J0 F3000\nM5\nG4 P0.15\nG0 X150 Y60\nM3 S1000\nG4 P0.15\n"
                  "G3 X150 Y120 R30\nG3 X150 Y60 R30\nM5\nG4 P0.15\nG0 X0 Y0\nM2\n");
  testing::RunResult r = testing::RunPenrelief({"plot", job, "--sim", "--png", png});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  Image ink = DecodePng(ReadFile(png), png);
  const Circle circles[] = {{80, 150, 30}, {150, 90, 30}};
  const double ppm = 10, areaH = 297, tol = 0.002 + 0.3 / 2 + 0.5 * std::sqrt(2.0) / ppm;
  double worst = 0;
  int64_t inked = 0;
  for (int y = 0; y < ink.height; ++y)
    for (int x = 0; x < ink.width; ++x) {
      if (ink.at(x, y)[0] > 127) continue;
      ++inked;
      double mx = (x + 0.5) / ppm, my = areaH - (y + 0.5) / ppm, d = 1e9;
      for (const Circle& c : circles)
        d = std::fmin(d, std::fabs(std::hypot(mx - c.cx, my - c.cy) - c.r));
      worst = std::fmax(worst, d);
    }
  EXPECT_GT(inked,
            2 * 2 * std::numbers::pi * 30 * ppm);  // two circles, a pen width of pixels across
  EXPECT_LE(worst, tol);
  int missing = 0;
  for (const Circle& c : circles)
    for (int k = 0; k < 3600; ++k) {
      double t = 2 * std::numbers::pi * k / 3600;
      int ix = static_cast<int>((c.cx + c.r * std::cos(t)) * ppm);
      int iy = static_cast<int>((areaH - (c.cy + c.r * std::sin(t))) * ppm);
      bool found = false;
      for (int dy = -1; dy <= 1 && !found; ++dy)
        for (int dx = -1; dx <= 1 && !found; ++dx) found = ink.at(ix + dx, iy + dy)[0] <= 127;
      missing += !found;
    }
  EXPECT_EQ(missing, 0);
  RecordProperty("worst_mm", std::to_string(worst));
}

}  // namespace
}  // namespace penrelief
