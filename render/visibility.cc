#include "render/visibility.h"

#include <algorithm>
#include <cmath>

namespace penrelief {
namespace {

constexpr double kStepSamples = 0.5;  // visibility is tested every half mask sample
constexpr int kBisections = 5;

}  // namespace

VisibilityMask::VisibilityMask(const DepthRaster& raster, const Camera& camera,
                               double depthTolerance)
    : camera_(camera),
      width_(raster.width),
      height_(raster.height),
      ss_(raster.supersample),
      keep_(1.0 - depthTolerance),
      farthestInvDepth(raster.invDepth.size()) {
  // Separable 3 x 3 minimum of inverse depth (the farthest surface nearby).
  BigVector<float> rows(raster.invDepth.size());
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x) {
      float m = raster.invDepth[raster.Index(x, y)];
      if (x > 0) m = std::min(m, raster.invDepth[raster.Index(x - 1, y)]);
      if (x + 1 < width_) m = std::min(m, raster.invDepth[raster.Index(x + 1, y)]);
      rows[raster.Index(x, y)] = m;
    }
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x) {
      float m = rows[raster.Index(x, y)];
      if (y > 0) m = std::min(m, rows[raster.Index(x, y - 1)]);
      if (y + 1 < height_) m = std::min(m, rows[raster.Index(x, y + 1)]);
      farthestInvDepth[raster.Index(x, y)] = m;
    }
}

bool VisibilityMask::Visible(const glm::dvec3& world) const {
  ScreenPoint s = camera_.Project(world);
  if (!(s.depth > camera_.nearM())) return false;
  double sx = s.px.x * ss_, sy = s.px.y * ss_;
  if (!(sx >= 0 && sy >= 0 && sx < width_ && sy < height_)) return false;
  float far = farthestInvDepth[static_cast<size_t>(sy) * width_ + static_cast<size_t>(sx)];
  return 1.0 / s.depth >= far * keep_;
}

StrokeSet ClipToVisible(const StrokeSet& in, const VisibilityMask& mask, const Camera& camera,
                        ClipStats* statsOut) {
  ClipStats stats;
  StrokeSet out;
  out.pageWidthMm = camera.pageWidthMm();
  out.pageHeightMm = camera.pageHeightMm();
  const double ss = mask.supersample();
  std::vector<glm::dvec3> pts;
  std::vector<float> ws;
  std::vector<glm::dvec2> page;
  auto flush = [&](StrokeClass cls) {
    if (pts.size() >= 2) out.Add(cls, pts, ws, page);
    pts.clear();
    ws.clear();
    page.clear();
  };
  for (const StrokeSet::Stroke& s : in.strokes) {
    bool open = false;
    auto addPoint = [&](const glm::dvec3& p, float w) {
      pts.push_back(p);
      ws.push_back(w);
      page.push_back(camera.PageFromScreen(camera.Project(p).px));
    };
    for (uint32_t i = s.first; i + 1 < s.first + s.count; ++i) {
      const glm::dvec3 a = in.world[i], b = in.world[i + 1];
      const float wa = in.widthPt[i], wb = in.widthPt[i + 1];
      auto at = [&](double t) { return a + (b - a) * t; };
      auto widthAt = [&](double t) { return static_cast<float>(wa + (wb - wa) * t); };
      auto vis = [&](double t) {
        ++stats.samples;
        return mask.Visible(at(t));
      };
      // Enough samples that consecutive ones are half a mask sample apart on screen.
      ScreenPoint pa = camera.Project(a), pb = camera.Project(b);
      double lenPx = (pa.depth > camera.nearM() && pb.depth > camera.nearM())
                         ? glm::length(pb.px - pa.px)
                         : static_cast<double>(camera.width() + camera.height());
      int n = std::max(1, static_cast<int>(std::ceil(lenPx * ss / kStepSamples)));
      n = std::min(n, 1 << 16);
      bool prev = vis(0.0);
      if (prev && !open) {
        addPoint(a, wa);
        open = true;
      }
      for (int k = 1; k <= n; ++k) {
        double t0 = static_cast<double>(k - 1) / n, t1 = static_cast<double>(k) / n;
        bool cur = vis(t1);
        if (cur != prev) {
          double lo = t0, hi = t1;
          for (int it = 0; it < kBisections; ++it) {
            double mid = 0.5 * (lo + hi);
            (vis(mid) == prev ? lo : hi) = mid;
          }
          double tc = prev ? lo : hi;
          if (prev) {
            addPoint(at(tc), widthAt(tc));
            flush(s.cls);
            open = false;
          } else {
            addPoint(at(tc), widthAt(tc));
            open = true;
          }
        }
        prev = cur;
      }
      if (prev) addPoint(b, wb);
    }
    flush(s.cls);
  }
  if (statsOut) *statsOut = stats;
  return out;
}

std::array<double, kStrokeClassCount> PageLengthMm(const StrokeSet& strokes) {
  std::array<double, kStrokeClassCount> len{};
  if (!strokes.HasPage()) return len;
  for (const StrokeSet::Stroke& s : strokes.strokes)
    for (uint32_t i = s.first; i + 1 < s.first + s.count; ++i)
      len[static_cast<int>(s.cls)] += glm::length(strokes.page[i + 1] - strokes.page[i]);
  return len;
}

}  // namespace penrelief
