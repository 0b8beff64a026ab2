#include "tests/drivers/drivers_test_util.h"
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

std::vector<int64_t> Ink(const std::vector<Seg>& segs, double pxPerMm) {
  std::vector<int64_t> px;
  for (const Seg& s : segs) {
    double len = std::hypot(s.x1 - s.x0, s.y1 - s.y0);
    int n = std::max(1, static_cast<int>(std::ceil(len * pxPerMm * 2)));
    for (int i = 0; i <= n; ++i) {
      double t = static_cast<double>(i) / n;
      auto ix = static_cast<int64_t>(std::floor((s.x0 + t * (s.x1 - s.x0)) * pxPerMm));
      auto iy = static_cast<int64_t>(std::floor((s.y0 + t * (s.y1 - s.y0)) * pxPerMm));
      px.push_back(iy * 100000 + ix);
    }
  }
  std::sort(px.begin(), px.end());
  px.erase(std::unique(px.begin(), px.end()), px.end());
  return px;
}

int64_t Unmatched(const std::vector<int64_t>& a, const std::vector<int64_t>& b, int tol) {
  int64_t missing = 0;
  for (int64_t p : a) {
    bool found = false;
    for (int dy = -tol; dy <= tol && !found; ++dy)
      for (int dx = -tol; dx <= tol && !found; ++dx)
        found = std::binary_search(b.begin(), b.end(), p + dy * 100000 + dx);
    if (!found) ++missing;
  }
  return missing;
}

double Length(const std::vector<Seg>& segs) {
  double l = 0;
  for (const Seg& s : segs) l += std::hypot(s.x1 - s.x0, s.y1 - s.y0);
  return l;
}

}  // namespace penrelief::testing
