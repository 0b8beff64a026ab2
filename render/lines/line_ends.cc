#include "render/lines/line_ends.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace penrelief::lines {
namespace {

struct End {
  glm::dvec2 p{0.0};
  glm::dvec2 out{0.0};  // unit, away from its line
  uint32_t stroke = 0;
};

// Points bucketed on the page, each with the stroke it belongs to.
class Buckets {
 public:
  Buckets(double w, double h, double cell)
      : cell_(cell),
        nx_(std::max(1, static_cast<int>(std::ceil(w / cell)) + 1)),
        ny_(std::max(1, static_cast<int>(std::ceil(h / cell)) + 1)),
        cells_(static_cast<size_t>(nx_) * ny_) {}
  void Add(glm::dvec2 p, uint32_t id) { cells_[Cell(p)].push_back({p, id}); }
  // Calls f(point, id) for every point within r of q (and some a little beyond).
  template <typename F>
  void Near(glm::dvec2 q, double r, F&& f) const {
    int x0 = std::clamp(static_cast<int>((q.x - r) / cell_), 0, nx_ - 1);
    int x1 = std::clamp(static_cast<int>((q.x + r) / cell_), 0, nx_ - 1);
    int y0 = std::clamp(static_cast<int>((q.y - r) / cell_), 0, ny_ - 1);
    int y1 = std::clamp(static_cast<int>((q.y + r) / cell_), 0, ny_ - 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x)
        for (const auto& [p, id] : cells_[static_cast<size_t>(y) * nx_ + x]) f(p, id);
  }

 private:
  size_t Cell(glm::dvec2 p) const {
    int x = std::clamp(static_cast<int>(p.x / cell_), 0, nx_ - 1);
    int y = std::clamp(static_cast<int>(p.y / cell_), 0, ny_ - 1);
    return static_cast<size_t>(y) * nx_ + x;
  }
  double cell_;
  int nx_, ny_;
  std::vector<std::vector<std::pair<glm::dvec2, uint32_t>>> cells_;
};

// Both ends of every form line, pointing away from it.
std::vector<End> FormLineEnds(const StrokeSet& set) {
  std::vector<End> ends;
  for (uint32_t k = 0; k < set.strokes.size(); ++k) {
    const StrokeSet::Stroke& s = set.strokes[k];
    if (s.cls != StrokeClass::FormLine || s.count < 2) continue;
    const glm::dvec2 a = set.page[s.first], b = set.page[s.first + 1];
    const glm::dvec2 y = set.page[s.first + s.count - 1], z = set.page[s.first + s.count - 2];
    if (glm::distance(a, b) > 0) ends.push_back({a, glm::normalize(a - b), k});
    if (glm::distance(y, z) > 0) ends.push_back({y, glm::normalize(y - z), k});
  }
  return ends;
}

}  // namespace

EndAlignment MeasureEndAlignment(const StrokeSet& set, const EndAlignmentParams& prm) {
  EndAlignment out;
  const double pen = prm.penWidthMm;
  const double cell = std::max(prm.acrossMaxPen, prm.alongFarPen) * pen;
  Buckets lines(set.pageWidthMm, set.pageHeightMm, 2.0 * pen);
  for (uint32_t k = 0; k < set.strokes.size(); ++k) {
    const StrokeSet::Stroke& s = set.strokes[k];
    if (s.cls != StrokeClass::FormLine) continue;
    for (uint32_t i = s.first; i + 1 < s.first + s.count; ++i) {
      const glm::dvec2 a = set.page[i], b = set.page[i + 1];
      out.lengthMm += glm::distance(a, b);
      const int n = std::max(1, static_cast<int>(std::ceil(glm::distance(a, b) / (0.5 * pen))));
      for (int j = 0; j <= n; ++j) lines.Add(glm::mix(a, b, static_cast<double>(j) / n), k);
    }
  }
  // Ends whose slope goes on beyond them: two other lines pass 2 to 5 pen
  // widths further on, within 4 across (not the drawing's edge, where its
  // neighbours end too).
  std::vector<End> inside;
  for (const End& e : FormLineEnds(set)) {
    const glm::dvec2 across(-e.out.y, e.out.x);
    uint32_t first = UINT32_MAX;
    bool two = false;
    lines.Near(e.p + 3.5 * pen * e.out, 5.0 * pen, [&](glm::dvec2 p, uint32_t id) {
      const glm::dvec2 d = p - e.p;
      const double along = glm::dot(d, e.out);
      if (id == e.stroke || along < 2.0 * pen || along > 5.0 * pen ||
          std::abs(glm::dot(d, across)) > 4.0 * pen)
        return;
      if (first == UINT32_MAX)
        first = id;
      else if (id != first)
        two = true;
    });
    if (two) inside.push_back(e);
  }
  out.ends = inside.size();
  Buckets ends(set.pageWidthMm, set.pageHeightMm, cell);
  for (uint32_t i = 0; i < inside.size(); ++i) ends.Add(inside[i].p, i);
  const double acrossLo = prm.acrossMinPen * pen, acrossHi = prm.acrossMaxPen * pen;
  const double nearAlong = prm.alongNearPen * pen, farAlong = prm.alongFarPen * pen;
  const double slotGap = prm.slotGapPen * pen;
  for (const End& e : inside) {
    const glm::dvec2 across(-e.out.y, e.out.x);
    bool gap = false;
    ends.Near(e.p, std::hypot(acrossHi, farAlong), [&](glm::dvec2 p, uint32_t j) {
      if (inside[j].stroke == e.stroke) return;
      const glm::dvec2 d = p - e.p;
      const double c = std::abs(glm::dot(d, across)), a = std::abs(glm::dot(d, e.out));
      if (c <= acrossLo && glm::dot(d, e.out) > 0 && a <= slotGap) gap = true;
      if (c <= acrossLo || c > acrossHi || a > farAlong) return;
      ++out.farPairs;
      if (a <= nearAlong) ++out.nearPairs;
    });
    out.slotGaps += gap;
  }
  if (out.farPairs > 0)
    out.alignment = (static_cast<double>(out.nearPairs) / static_cast<double>(out.farPairs)) /
                    (nearAlong / farAlong);
  return out;
}

}  // namespace penrelief::lines
