// A window's frame against the headless ink PNG of the same job: the paper's
// rectangle cut from the frame (where FitArea puts it), the PNG resampled to
// its size by area averaging, and the inked pixels of both compared.
#pragma once

#include "core/png_io.h"

namespace penrelief::viewer {

struct InkComparison {
  double iou = 0;  // |both inked| / |either inked|
  long long frameInked = 0, canvasInked = 0, both = 0;
  int width = 0, height = 0;  // the paper in the frame, pixels
};

// `frame`: RGBA (or grey) of the whole framebuffer; `canvas`: the simulator's
// grey paper of the area widthMm x heightMm. A pixel is inked when its luma
// (or its area-averaged grey) is below `threshold`.
InkComparison CompareInk(const Image& frame, const Image& canvas, double widthMm, double heightMm,
                         int threshold = 128);

}  // namespace penrelief::viewer
