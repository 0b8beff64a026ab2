// The ink model the simulator's paper and the simulator window share: a pen
// of round tip inks the pixels whose centres lie within half its width of
// the segment it moves along (area millimetres, top-left origin, y down); a
// centre exactly on the rim is outside, whatever the rounding.
#pragma once

#include <cstdint>

namespace penrelief::sim {

struct SimConfig;

// Pixels [x0, x1) x [y0, y1); empty when x0 >= x1 or y0 >= y1.
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool Empty() const { return x0 >= x1 || y0 >= y1; }
  void Add(const PixelRect& r);
};

// The paper's raster for a machine area: pixels per millimetre (coarser than
// asked for on a huge area, so the canvas stays under 256 M pixels) and size.
struct CanvasGeometry {
  double pxPerMm = 10;
  int width = 1, height = 1;
};
CanvasGeometry CanvasFor(const SimConfig& config);

// Inks segment a-b (area mm) on a width x height 8-bit canvas (0 = ink, row 0
// at the area's top); returns the pixels it may have changed.
PixelRect InkSegment(uint8_t* canvas, int width, int height, double pxPerMm, double penWidthMm,
                     double ax, double ay, double bx, double by);

}  // namespace penrelief::sim
