// Simplifying a drawing's lines within a tolerance (Douglas-Peucker, the
// linesimplify step of plotter pipelines such as vpype), widths kept.
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "core/segment.h"
#include "toolpath/toolpath.h"

namespace penrelief::toolpath {

namespace {

double PointSegmentDistance(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
  const glm::dvec2 ab = b - a;
  return std::sqrt(SegmentDistance2(p.x, p.y, a.x, a.y, ab.x, ab.y, glm::dot(ab, ab)));
}

// Marks the vertices Douglas-Peucker keeps in [lo, hi] (both ends kept).
void DouglasPeucker(const glm::dvec2* p, uint32_t lo, uint32_t hi, double tol,
                    std::vector<uint8_t>& keep, std::vector<std::pair<uint32_t, uint32_t>>& stack,
                    std::vector<uint32_t>& ties) {
  stack.clear();
  stack.emplace_back(lo, hi);
  while (!stack.empty()) {
    auto [a, b] = stack.back();
    stack.pop_back();
    double worst = -1;
    uint32_t at = 0;
    // Exact ties (a drawing repeated over itself) split at their middle one,
    // so repeats cost n log n, not n^2; otherwise the first farthest point.
    ties.clear();
    for (uint32_t i = a + 1; i < b; ++i) {
      double dist = PointSegmentDistance(p[i], p[a], p[b]);
      if (dist > worst) {
        worst = dist, at = i;
        ties.clear();
      }
      if (dist == worst) ties.push_back(i);
    }
    if (ties.size() > 2) at = ties[ties.size() / 2];
    if (worst > tol) {
      keep[at] = 1;
      stack.emplace_back(a, at);
      stack.emplace_back(at, b);
    }
  }
}

}  // namespace

Drawing SimplifyLines(const Drawing& d, double tol, double* maxDeviationMm) {
  Drawing out;
  out.pageWidthMm = d.pageWidthMm;
  out.pageHeightMm = d.pageHeightMm;
  out.layers = d.layers;
  out.lines.reserve(d.lines.size());
  std::vector<uint8_t> keep;
  std::vector<std::pair<uint32_t, uint32_t>> stack;
  std::vector<uint32_t> ties;
  double worstKept = 0;
  for (const Drawing::Line& l : d.lines) {
    const glm::dvec2* p = d.pts.data() + l.first;
    const float* w = d.widthMm.data() + l.first;
    keep.assign(l.count, 0);
    keep[0] = keep[l.count - 1] = 1;
    // Runs of one width are simplified alone; their ends are where widths change.
    uint32_t runStart = 0;
    for (uint32_t i = 1; i < l.count; ++i) {
      const bool last = i == l.count - 1;
      if (last || w[i] != w[i - 1]) {
        keep[i] = 1;
        DouglasPeucker(p, runStart, i, tol, keep, stack, ties);
        runStart = i;
      }
    }
    Drawing::Line nl = l;
    nl.first = static_cast<uint32_t>(out.pts.size());
    uint32_t prevKept = 0;
    for (uint32_t i = 0; i < l.count; ++i) {
      if (!keep[i]) continue;
      for (uint32_t j = prevKept + 1; j < i; ++j)
        worstKept = std::max(worstKept, PointSegmentDistance(p[j], p[prevKept], p[i]));
      out.pts.push_back(p[i]);
      out.widthMm.push_back(w[i]);
      prevKept = i;
    }
    nl.count = static_cast<uint32_t>(out.pts.size()) - nl.first;
    out.lines.push_back(nl);
  }
  if (maxDeviationMm) *maxDeviationMm = worstKept;
  return out;
}

}  // namespace penrelief::toolpath
