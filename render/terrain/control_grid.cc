#include "render/terrain/control_grid.h"

#include <algorithm>
#include <cmath>

namespace penrelief::terrain {
namespace {

// The fractional index of `v` among increasing `nodes`, linear between them.
double IndexAlong(const std::vector<double>& nodes, double v) {
  const size_t n = nodes.size();
  if (n < 2) return 0.0;
  if (v <= nodes.front()) return (v - nodes[0]) / (nodes[1] - nodes[0]);
  if (v >= nodes.back()) return (n - 1) + (v - nodes[n - 1]) / (nodes[n - 1] - nodes[n - 2]);
  const size_t k =
      static_cast<size_t>(std::upper_bound(nodes.begin(), nodes.end(), v) - nodes.begin()) - 1;
  return k + (v - nodes[k]) / (nodes[k + 1] - nodes[k]);
}

// Half the distance to each neighbour of node k along one axis.
double HalfSpans(const ControlGrid& g, int k, int n, bool alongX) {
  auto at = [&](int q) { return alongX ? g.NodeX(q) : g.NodeY(q); };
  const double lo = k > 0 ? at(k) - at(k - 1) : at(1) - at(0);
  const double hi = k + 1 < n ? at(k + 1) - at(k) : at(n - 1) - at(n - 2);
  return 0.5 * (lo + hi);
}

}  // namespace

glm::dvec2 ControlGrid::IndexAt(glm::dvec2 crs) const {
  if (!Graded()) return (crs - origin) / spacing;
  return {IndexAlong(xs, crs.x), IndexAlong(ys, crs.y)};
}

glm::ivec2 ControlGrid::NearestNode(glm::dvec2 crs) const {
  const glm::dvec2 f = IndexAt(crs);
  return {std::clamp(static_cast<int>(std::lround(f.x)), 0, nx - 1),
          std::clamp(static_cast<int>(std::lround(f.y)), 0, ny - 1)};
}

double ControlGrid::CellArea(int i, int j) const {
  if (!Graded() || nx < 2 || ny < 2) return spacing * spacing;
  return HalfSpans(*this, i, nx, true) * HalfSpans(*this, j, ny, false);
}

}  // namespace penrelief::terrain
