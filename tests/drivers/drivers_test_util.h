// Helpers for the driver tests: scratch folders, synthetic plot jobs, pen
// traces compared as ink canvases, and running the real binary.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tests/test_util.h"

namespace penrelief::testing {

using Scratch = test::ScratchDir;

// A servo-pen job of `strokes` random polylines of `stepMm` segments inside
// the A4 area (seeded).
std::string MakeJob(uint32_t seed, int strokes, int pointsPerStroke = 12, double stepMm = 3.0);
// The same for a Z-pen machine homed to the top-left (y negative), A3 landscape.
std::string MakeZJob(uint32_t seed, int strokes, int pointsPerStroke = 12, double stepMm = 3.0);

struct Seg {
  double x0, y0, x1, y1;
};
// Inked pixels of segments on a grid of `pxPerMm`, as a sorted index list.
std::vector<int64_t> Ink(const std::vector<Seg>& segs, double pxPerMm = 10.0);
// Pixels of `a` with no pixel of `b` within `tol` pixels (Chebyshev).
int64_t Unmatched(const std::vector<int64_t>& a, const std::vector<int64_t>& b, int tol = 1);
double Length(const std::vector<Seg>& segs);

using test::RunResult;
// The binary, killed after `timeoutS` (driver tests can hang on a device).
inline RunResult RunPenrelief(const std::vector<std::string>& args, double timeoutS = 120) {
  return test::RunPenrelief(args, timeoutS);
}

}  // namespace penrelief::testing
