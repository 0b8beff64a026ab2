// The nearest point of a segment to a point, in one place: the parameter t in
// [0, 1] along a + t d (0 for a segment of no length) and the distance.
#pragma once

#include <algorithm>
#include <cmath>

namespace penrelief {

// t of the point of segment a + t (dx, dy), t in [0, 1], nearest p; len2 = dx^2 + dy^2.
inline double SegmentParam(double px, double py, double ax, double ay, double dx, double dy,
                           double len2) {
  return len2 > 0 ? std::clamp(((px - ax) * dx + (py - ay) * dy) / len2, 0.0, 1.0) : 0.0;
}

// Squared distance from p to segment a + t (dx, dy); len2 = dx^2 + dy^2.
inline double SegmentDistance2(double px, double py, double ax, double ay, double dx, double dy,
                               double len2) {
  const double t = SegmentParam(px, py, ax, ay, dx, dy, len2);
  const double ex = ax + t * dx - px, ey = ay + t * dy - py;
  return ex * ex + ey * ey;
}

// Distance from p to segment ab; *t, when given, gets the nearest point's parameter.
inline double SegmentDistance(double px, double py, double ax, double ay, double bx, double by,
                              double* t = nullptr) {
  const double dx = bx - ax, dy = by - ay;
  const double u = SegmentParam(px, py, ax, ay, dx, dy, dx * dx + dy * dy);
  if (t) *t = u;
  return std::hypot(ax + u * dx - px, ay + u * dy - py);
}

}  // namespace penrelief
