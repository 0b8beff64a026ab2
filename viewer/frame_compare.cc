#include "viewer/frame_compare.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "viewer/layout.h"

namespace penrelief::viewer {
namespace {

// Mean of `canvas` over the footprint of output pixel (x, y) of an ow x oh grid.
std::vector<double> AreaResample(const Image& canvas, int ow, int oh) {
  std::vector<double> out(static_cast<size_t>(ow) * oh, 0.0);
  const double sx = static_cast<double>(canvas.width) / ow,
               sy = static_cast<double>(canvas.height) / oh;
  for (int y = 0; y < oh; ++y) {
    const double y0 = y * sy, y1 = (y + 1) * sy;
    for (int x = 0; x < ow; ++x) {
      const double x0 = x * sx, x1 = (x + 1) * sx;
      double sum = 0, weight = 0;
      for (int cy = static_cast<int>(y0);
           cy < std::min(canvas.height, static_cast<int>(std::ceil(y1))); ++cy) {
        const double wy = std::min(y1, cy + 1.0) - std::max(y0, static_cast<double>(cy));
        for (int cx = static_cast<int>(x0);
             cx < std::min(canvas.width, static_cast<int>(std::ceil(x1))); ++cx) {
          const double wx = std::min(x1, cx + 1.0) - std::max(x0, static_cast<double>(cx));
          sum += wx * wy * canvas.at(cx, cy)[0];
          weight += wx * wy;
        }
      }
      out[static_cast<size_t>(y) * ow + x] = weight > 0 ? sum / weight : 255;
    }
  }
  return out;
}

}  // namespace

InkComparison CompareInk(const Image& frame, const Image& canvas, double widthMm, double heightMm,
                         int threshold) {
  const AreaLayout lay = FitArea(frame.width, frame.height, widthMm, heightMm);
  // Whole pixels inside the paper's rectangle, its border line left out.
  const int x0 = static_cast<int>(std::ceil(lay.left)) + 1;
  const int y0 = static_cast<int>(std::ceil(lay.top)) + 1;
  const int x1 = static_cast<int>(std::floor(lay.left + lay.width)) - 1;
  const int y1 = static_cast<int>(std::floor(lay.top + lay.height)) - 1;
  InkComparison c;
  c.width = std::max(0, x1 - x0), c.height = std::max(0, y1 - y0);
  if (c.width == 0 || c.height == 0) return c;
  // The canvas part those whole pixels cover.
  const double ppm = static_cast<double>(canvas.width) / widthMm;
  Image part(static_cast<int>(std::lround((x1 - x0) / lay.pxPerMm * ppm)),
             static_cast<int>(std::lround((y1 - y0) / lay.pxPerMm * ppm)), 1);
  const int ox = static_cast<int>(std::lround((x0 - lay.left) / lay.pxPerMm * ppm));
  const int oy = static_cast<int>(std::lround((y0 - lay.top) / lay.pxPerMm * ppm));
  for (int y = 0; y < part.height; ++y)
    for (int x = 0; x < part.width; ++x)
      part.at(x, y)[0] =
          canvas.at(std::min(canvas.width - 1, x + ox), std::min(canvas.height - 1, y + oy))[0];
  const std::vector<double> ref = AreaResample(part, c.width, c.height);
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) {
      const uint8_t* p = frame.at(x0 + x, y0 + y);
      const double luma = frame.channels >= 3 ? 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2] : p[0];
      const bool a = luma < threshold, b = ref[static_cast<size_t>(y) * c.width + x] < threshold;
      c.frameInked += a, c.canvasInked += b, c.both += a && b;
    }
  const long long either = c.frameInked + c.canvasInked - c.both;
  c.iou = either > 0 ? static_cast<double>(c.both) / static_cast<double>(either) : 1.0;
  return c;
}

}  // namespace penrelief::viewer
