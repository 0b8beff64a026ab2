// Helpers for the driver tests: scratch folders, synthetic plot jobs, pen
// traces compared as ink canvases, and running the real binary.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace penrelief::testing {

class Scratch {
 public:
  Scratch();
  ~Scratch();
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;
  std::string File(const std::string& name) const { return path_ + "/" + name; }
  std::string Write(const std::string& name, const std::string& text) const;

 private:
  std::string path_;
};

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

struct RunResult {
  int exitCode;
  std::string out, err;
};
// Runs the penrelief binary with arguments; stdin is /dev/null.
RunResult RunPenrelief(const std::vector<std::string>& args, double timeoutS = 120);

}  // namespace penrelief::testing
