#include "tests/support/jobs.h"
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

namespace penrelief::testing {

std::string MakeJob(uint32_t seed, int strokes, int pointsPerStroke, double stepMm) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(15.0, 195.0), turn(-1.0, 1.0);
  double heading = 0;
  std::string g = "; synthetic job\nG21\nG90\nM5\nG4 P0.15\n";
  char buf[96];
  for (int s = 0; s < strokes; ++s) {
    double x = pos(rng), y = pos(rng);
    std::snprintf(buf, sizeof buf, "G0 X%.3f Y%.3f\nM3 S1000\nG4 P0.15\n", x, y);
    g += buf;
    for (int p = 0; p < pointsPerStroke; ++p) {
      heading += turn(rng);
      x = std::clamp(x + stepMm * std::cos(heading), 1.0, 209.0);
      y = std::clamp(y + stepMm * std::sin(heading), 1.0, 296.0);
      std::snprintf(buf, sizeof buf, "G1 X%.3f Y%.3f F3000\n", x, y);
      g += buf;
    }
    g += "M5\nG4 P0.15\n";
  }
  g += "G0 X0 Y0\n";
  return g;
}

std::string MakeZJob(uint32_t seed, int strokes, int pointsPerStroke, double stepMm) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(20.0, 270.0), turn(-1.0, 1.0);
  double heading = 0;
  std::string g = "G21\nG90\nG0 Z3\n";
  char buf[96];
  for (int s = 0; s < strokes; ++s) {
    double x = pos(rng), y = -pos(rng);
    std::snprintf(buf, sizeof buf, "G0 X%.3f Y%.3f\nG1 Z0 F1200\nG4 P0.05\n", x, y);
    g += buf;
    for (int p = 0; p < pointsPerStroke; ++p) {
      heading += turn(rng);
      x = std::clamp(x + stepMm * std::cos(heading), 5.0, 400.0);
      y = std::clamp(y + stepMm * std::sin(heading), -290.0, -5.0);
      std::snprintf(buf, sizeof buf, "G1 X%.3f Y%.3f F2400\n", x, y);
      g += buf;
    }
    g += "G0 Z3\n";
  }
  g += "G0 X0 Y0\n";
  return g;
}

}  // namespace penrelief::testing
