#include "simulator/ink.h"

#include <algorithm>
#include <cmath>

#include "core/segment.h"
#include "simulator/simulator.h"

namespace penrelief::sim {

void PixelRect::Add(const PixelRect& r) {
  if (r.Empty()) return;
  if (Empty()) {
    *this = r;
    return;
  }
  x0 = std::min(x0, r.x0), y0 = std::min(y0, r.y0);
  x1 = std::max(x1, r.x1), y1 = std::max(y1, r.y1);
}

CanvasGeometry CanvasFor(const SimConfig& c) {
  constexpr double kMaxCanvasPixels = 256e6;
  const double area = std::max(1.0, c.canvasWidthMm * c.canvasHeightMm);
  CanvasGeometry g;
  g.pxPerMm = std::min(c.canvasPxPerMm, std::sqrt(kMaxCanvasPixels / area));
  g.width = std::max(1, static_cast<int>(std::lround(c.canvasWidthMm * g.pxPerMm)));
  g.height = std::max(1, static_cast<int>(std::lround(c.canvasHeightMm * g.pxPerMm)));
  return g;
}

PixelRect InkSegment(uint8_t* canvas, int w, int h, double ppm, double penWidthMm, double ax,
                     double ay, double bx, double by) {
  const double r = penWidthMm / 2;
  int x0 = std::max(0, static_cast<int>(std::floor((std::min(ax, bx) - r) * ppm)));
  int x1 = std::min(w - 1, static_cast<int>(std::ceil((std::max(ax, bx) + r) * ppm)));
  int y0 = std::max(0, static_cast<int>(std::floor((std::min(ay, by) - r) * ppm)));
  int y1 = std::min(h - 1, static_cast<int>(std::ceil((std::max(ay, by) + r) * ppm)));
  const double dx = bx - ax, dy = by - ay, len2 = dx * dx + dy * dy;
  for (int y = y0; y <= y1; ++y) {
    const double py = (y + 0.5) / ppm;
    for (int x = x0; x <= x1; ++x) {
      const double px = (x + 0.5) / ppm;
      if (SegmentDistance2(px, py, ax, ay, dx, dy, len2) <= r * r)
        canvas[static_cast<size_t>(y) * w + x] = 0;
    }
  }
  PixelRect changed{x0, y0, x1 + 1, y1 + 1};
  return changed;
}

}  // namespace penrelief::sim
