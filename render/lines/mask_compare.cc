#include "render/lines/mask_compare.h"

#include <algorithm>
#include <vector>

namespace penrelief::lines {
namespace {

// The minimum of 1/depth over each sample's 3 x 3 neighbourhood (as VisibilityMask keeps it).
std::vector<float> Farthest3x3(const mesh::DepthRaster& r) {
  const int w = r.width, h = r.height;
  std::vector<float> row(r.invDepth.size()), out(r.invDepth.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float m = r.invDepth[r.Index(x, y)];
      if (x > 0) m = std::min(m, r.invDepth[r.Index(x - 1, y)]);
      if (x + 1 < w) m = std::min(m, r.invDepth[r.Index(x + 1, y)]);
      row[r.Index(x, y)] = m;
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float m = row[r.Index(x, y)];
      if (y > 0) m = std::min(m, row[r.Index(x, y - 1)]);
      if (y + 1 < h) m = std::min(m, row[r.Index(x, y + 1)]);
      out[r.Index(x, y)] = m;
    }
  return out;
}

}  // namespace

MaskAgreement CompareMasks(const mesh::DepthRaster& a, const mesh::DepthRaster& b,
                           double depthTolerance) {
  MaskAgreement m;
  const std::vector<float> fa = Farthest3x3(a), fb = Farthest3x3(b);
  const double keep = 1.0 - depthTolerance;
  for (size_t i = 0; i < a.invDepth.size(); ++i) {
    const float da = a.invDepth[i], db = b.invDepth[i];
    const bool sa = da > 0.0f, sb = db > 0.0f;
    if (!sa && !sb) continue;
    ++m.covered;
    if (sa && !sb) {
      ++m.onlyA;
      continue;
    }
    if (!sa && sb) {
      ++m.onlyB;
      continue;
    }
    if (da >= fb[i] * keep && db >= fa[i] * keep) ++m.agreeing;
  }
  return m;
}

double InkIoU(const Image& a, const Image& b, uint8_t threshold) {
  size_t both = 0, either = 0;
  for (size_t i = 0; i < a.pixels.size() && i < b.pixels.size(); ++i) {
    const bool ia = a.pixels[i] < threshold, ib = b.pixels[i] < threshold;
    both += ia && ib;
    either += ia || ib;
  }
  return either ? static_cast<double>(both) / either : 1.0;
}

size_t InkedPixels(const Image& image, uint8_t threshold) {
  return static_cast<size_t>(std::count_if(image.pixels.begin(), image.pixels.end(),
                                           [threshold](uint8_t v) { return v < threshold; }));
}

}  // namespace penrelief::lines
