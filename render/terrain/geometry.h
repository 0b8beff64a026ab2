// Small geometric value types shared by the render stages.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <glm/glm.hpp>

namespace penrelief::terrain {

// The power of two nearest x (at least 1) on a log scale, as its exponent:
// sizes that are a mean (node spacings, facet counts) round both ways alike.
inline int NearestPowerOfTwoExponent(double x) {
  return static_cast<int>(std::lround(std::log2(std::max(x, 1.0))));
}

// An axis-aligned rectangle; empty when min > max on either axis.
struct Box2 {
  glm::dvec2 min{std::numeric_limits<double>::infinity()};
  glm::dvec2 max{-std::numeric_limits<double>::infinity()};

  bool Empty() const { return !(min.x <= max.x && min.y <= max.y); }
  void Extend(glm::dvec2 p) {
    min = glm::min(min, p);
    max = glm::max(max, p);
  }
  bool Contains(glm::dvec2 p) const {
    return p.x >= min.x && p.x <= max.x && p.y >= min.y && p.y <= max.y;
  }
  Box2 Intersect(const Box2& o) const { return {glm::max(min, o.min), glm::min(max, o.max)}; }
  Box2 Expanded(double d) const { return {min - d, max + d}; }
  glm::dvec2 Size() const { return max - min; }
};

// A plane n . p + d = 0; points with n . p + d >= 0 are inside.
struct Plane {
  glm::dvec3 n{0.0};
  double d = 0.0;
  double Distance(const glm::dvec3& p) const { return glm::dot(n, p) + d; }
};

// True when p lies inside (or on) the simple polygon `poly` (even-odd rule).
inline bool PointInPolygon(const std::vector<glm::dvec2>& poly, glm::dvec2 p) {
  bool inside = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const glm::dvec2& a = poly[i];
    const glm::dvec2& b = poly[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x)
      inside = !inside;
  }
  return inside;
}

// The x at which the edges of `poly` cross the line at height y, sorted, each
// computed as PointInPolygon computes it: (x, y) is inside exactly when an odd
// number of them lie beyond x (InsideRow). For testing a row of points at once.
inline std::vector<double> RowCrossings(const std::vector<glm::dvec2>& poly, double y) {
  std::vector<double> xs;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const glm::dvec2& a = poly[i];
    const glm::dvec2& b = poly[j];
    if ((a.y > y) != (b.y > y)) xs.push_back((b.x - a.x) * (y - a.y) / (b.y - a.y) + a.x);
  }
  std::sort(xs.begin(), xs.end());
  return xs;
}

inline bool InsideRow(const std::vector<double>& crossings, double x) {
  return (crossings.end() - std::upper_bound(crossings.begin(), crossings.end(), x)) % 2 == 1;
}

}  // namespace penrelief::terrain
