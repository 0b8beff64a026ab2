// Where the simulator window puts the machine's area: fitted, centred and to
// scale in the framebuffer above the status line. GL-free, so tests can find
// the paper in a screenshot.
#pragma once

namespace penrelief::viewer {

inline constexpr int kStatusLinePx = 44;  // the status line's height at the bottom
inline constexpr int kMarginPx = 16;

struct AreaLayout {
  double left = 0, top = 0;  // framebuffer pixels, top-left origin
  double pxPerMm = 1;
  double width = 0, height = 0;  // the area's size in pixels
};

// The area (widthMm x heightMm) fitted into a framebuffer of fbWidth x fbHeight.
inline AreaLayout FitArea(int fbWidth, int fbHeight, double widthMm, double heightMm) {
  const double w = fbWidth - 2.0 * kMarginPx, h = fbHeight - kStatusLinePx - 2.0 * kMarginPx;
  AreaLayout l;
  l.pxPerMm = w / widthMm < h / heightMm ? w / widthMm : h / heightMm;
  if (l.pxPerMm <= 0) l.pxPerMm = 1e-3;
  l.width = widthMm * l.pxPerMm, l.height = heightMm * l.pxPerMm;
  l.left = (fbWidth - l.width) / 2;
  l.top = (fbHeight - kStatusLinePx - l.height) / 2;
  return l;
}

}  // namespace penrelief::viewer
