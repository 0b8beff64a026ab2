#include "tests/support/jobs.h"
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include <glm/glm.hpp>

namespace penrelief::testing {

machine::MachineProfile Servo() {
  return machine::LoadMachine(machine::DefaultMachinePath());
}

namespace {

// A machine's synthetic job: where strokes start and stay, and its words.
struct JobShape {
  double startLo, startHi;  // each stroke starts at a uniform (x, ySign * y) in this range
  double ySign;
  glm::dvec2 lo, hi;  // the walk is clamped to this box
  const char* head;
  const char* penDown;  // after the travel to a stroke's start
  const char* penUp;
  int feed;
};

// `strokes` seeded random walks of `pointsPerStroke` steps of `stepMm`.
std::string RandomStrokes(const JobShape& k, uint32_t seed, int strokes, int pointsPerStroke,
                          double stepMm) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(k.startLo, k.startHi), turn(-1.0, 1.0);
  double heading = 0;
  std::string g = k.head;
  char buf[96];
  for (int s = 0; s < strokes; ++s) {
    double x = pos(rng), y = k.ySign * pos(rng);
    std::snprintf(buf, sizeof buf, "G0 X%.3f Y%.3f\n", x, y);
    g += buf;
    g += k.penDown;
    for (int p = 0; p < pointsPerStroke; ++p) {
      heading += turn(rng);
      x = std::clamp(x + stepMm * std::cos(heading), k.lo.x, k.hi.x);
      y = std::clamp(y + stepMm * std::sin(heading), k.lo.y, k.hi.y);
      std::snprintf(buf, sizeof buf, "G1 X%.3f Y%.3f F%d\n", x, y, k.feed);
      g += buf;
    }
    g += k.penUp;
  }
  g += "G0 X0 Y0\n";
  return g;
}

}  // namespace

std::string MakeJob(uint32_t seed, int strokes, int pointsPerStroke, double stepMm) {
  const JobShape servo{15.0,
                       195.0,
                       1.0,
                       {1.0, 1.0},
                       {209.0, 296.0},
                       "; synthetic job\nG21\nG90\nM5\nG4 P0.15\n",
                       "M3 S1000\nG4 P0.15\n",
                       "M5\nG4 P0.15\n",
                       3000};
  return RandomStrokes(servo, seed, strokes, pointsPerStroke, stepMm);
}

std::string MakeZJob(uint32_t seed, int strokes, int pointsPerStroke, double stepMm) {
  const JobShape z{20.0,
                   270.0,
                   -1.0,
                   {5.0, -290.0},
                   {400.0, -5.0},
                   "G21\nG90\nG0 Z3\n",
                   "G1 Z0 F1200\nG4 P0.05\n",
                   "G0 Z3\n",
                   2400};
  return RandomStrokes(z, seed, strokes, pointsPerStroke, stepMm);
}

}  // namespace penrelief::testing
